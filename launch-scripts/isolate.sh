# Source this: `isolate CMD ARGS...` runs CMD in a private network namespace
# (loopback only, brought up), so no DDS discovery leaves the machine.
#
# Tries `unshare -n` (root), then `unshare -rn` (an unprivileged user
# namespace, where the kernel allows it: most desktop distributions), and
# otherwise says what to do. Used by run-node.sh --isolated, try-it.sh and
# tests/ros/run.sh.

isolate_method() {
  if unshare -n true 2>/dev/null; then
    printf "%s\n" -n
  elif unshare -rn true 2>/dev/null; then
    printf "%s\n" -rn
  else
    return 1
  fi
}

isolate() {
  local how
  if ! how="$(isolate_method)"; then
    cat >&2 <<'MSG'
isolate: cannot make a private network namespace here:
  `unshare -n` needs root, and `unshare -rn` needs unprivileged user namespaces,
  which this kernel refuses. Either
  - run as root (sudo), or
  - allow user namespaces (e.g. `sysctl kernel.unprivileged_userns_clone=1` on
    Debian, `sysctl user.max_user_namespaces=15000`, or on Ubuntu >= 24.04
    `sysctl kernel.apparmor_restrict_unprivileged_userns=0`), or
  - run without isolation on a machine of your own, keeping discovery on this
    host: export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and call the script
    without --isolated).
MSG
    return 1
  fi
  unshare "$how" -- sh -c 'ip link set lo up && exec "$@"' sh "$@"
}
