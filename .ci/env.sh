# Sourced by every script in .ci/ (bash), with the script's default ROS_DOMAIN_ID as $1:
# the ROS 2 network kept on loopback, a domain of its own (every rclpy process the
# tests start also gets its own ROS_DOMAIN_ID), ROS logs out of the home directory, and
# the RMW the wheels install (another one exits 102).
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$1}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$(mktemp -d)}"
export CI=true
unset RMW_IMPLEMENTATION

suite_passed() {  # RC: pytest's exit status, with 5 (it collected no test) counted as a pass
    [ "$1" -eq 5 ] && echo 0 || echo "$1"
}

clean_shared_memory() {  # VENV: drop the Fast DDS shared-memory segments its tests left
    [ -x "$1/bin/fastdds" ] && "$1/bin/fastdds" shm clean >/dev/null 2>&1
    return 0
}
