"""A ROS 2 subscriber run as a separate process by the tests.

Usage: python _ros_listener.py OUT.pkl TIMEOUT_S TOPIC=TYPE=COUNT ...
Subscribes (raw CDR, RELIABLE, depth 100) to each topic, prints READY once the
subscriptions exist, and exits when every topic got COUNT messages or after TIMEOUT_S.
Writes a pickle: {"messages": [(topic, monotonic_s, cdr_bytes), ...], "timed_out": bool}.
Network comes from the environment the test sets (domain id, LOCALHOST discovery).
"""
import importlib
import pickle
import sys
import time

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions


LINGER_S = 10.0


def msg_class(name):
    pkg, sub, typ = name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{sub}"), typ)


def main():
    out, timeout = sys.argv[1], float(sys.argv[2])
    specs = [a.split("=") for a in sys.argv[3:]]
    ctx = Context()
    rclpy.init(args=["--ros-args", "--disable-external-lib-logs"], context=ctx,
               signal_handler_options=SignalHandlerOptions.NO)
    node = Node("mpsframe_test_listener", context=ctx)
    got, want = {}, {t: int(c) for t, _, c in specs}
    messages = []
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE)

    def cb_for(topic):
        def cb(data):
            messages.append((topic, time.monotonic(), bytes(data)))
            got[topic] = got.get(topic, 0) + 1
        return cb

    subs = [node.create_subscription(msg_class(typ), topic, cb_for(topic), qos, raw=True) for topic, typ, _ in specs]
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    print("READY", flush=True)
    end = time.monotonic() + timeout
    while time.monotonic() < end and any(got.get(t, 0) < c for t, c in want.items()):
        ex.spin_once(timeout_sec=0.05)
    timed_out = any(got.get(t, 0) < c for t, c in want.items())
    with open(out, "wb") as fh:
        pickle.dump({"messages": messages, "timed_out": timed_out}, fh)
    # Tear down only after the publishing process has gone (up to LINGER_S): when both
    # participants were destroyed at the same moment, Fast DDS's participant deletion
    # (rclpy destroy_node) hung now and then (2 in about 50 runs of test_replay.py).
    end = time.monotonic() + LINGER_S
    while time.monotonic() < end and any(node.count_publishers(t) > 0 for t, _, _ in specs):
        ex.spin_once(timeout_sec=0.05)
    del subs
    ex.shutdown()
    node.destroy_node()
    ctx.try_shutdown()


if __name__ == "__main__":
    main()
