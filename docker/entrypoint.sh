#!/bin/sh
# rbplan-entrypoint: the image's ENTRYPOINT (docs/CONTAINER.md).
#
#   rbplan-entrypoint [--flag=value ...]   runs rbplan-server with those flags
#   rbplan-entrypoint PROGRAM [ARGS ...]   runs PROGRAM instead (rbplan, rbplan-sim,
#                                          rbplan-load, sh, ...): the image carries
#                                          the clients too
#
# Configuration by environment: every RBPLAN_<NAME>=value becomes the server
# flag --<name>=value (NAME lowercased: RBPLAN_MAX_SESSIONS=500 ->
# --max_sessions=500, RBPLAN_PORT=6000 -> --port=6000). A flag given on the
# command line wins over its variable. Empty variables are skipped, as are the
# entrypoint's own settings: RBPLAN_ENTRYPOINT_* (RBPLAN_ENTRYPOINT_DEBUG=1
# prints the final command on stderr) and RBPLAN_HEALTH_* (the health check's),
# the clients' RBPLAN_TOKEN,
# and Kubernetes' service-link variables (RBPLAN_SERVICE_*, RBPLAN_PORT_<N>_*,
# RBPLAN_<X>_SERVICE_HOST/PORT, RBPLAN_<X>_PORT_<N>_*, values tcp://...).
# --host defaults to 0.0.0.0: inside a container loopback is private.
#
# The server's effective address goes to $RBPLAN_HEALTH_ADDR_FILE (default
# /tmp/rbplan-server.addr) for rbplan-healthcheck, so a port given as a flag
# is probed as well as one given as RBPLAN_PORT.
set -eu

server=rbplan-server
# Flag names as absl spells them, C identifiers (max_sessions); rbplan-server
# also accepts --max-sessions for the same flag.

case "${1:-}" in
  "" | -*) ;;
  *) exec "$@" ;;
esac

# True when the arguments after the first already set flag $1
# (--name, --name=value, "--name value", and absl's --noname for booleans),
# in either spelling: rbplan-server reads --max-sessions as --max_sessions.
has_flag() {
  name=$1
  shift
  for arg in "$@"; do
    case "$arg" in
      --*) given=$(printf '%s' "${arg#--}" | sed 's/=.*//' | tr - _) ;;
      -*) given=$(printf '%s' "${arg#-}" | sed 's/=.*//' | tr - _) ;;
      *) continue ;;
    esac
    if [ "$given" = "$name" ] || [ "$given" = "no$name" ]; then return 0; fi
  done
  return 1
}

# The value flag $1 has on the command line after it, or nothing.
flag_value() {
  name=$1
  shift
  while [ $# -gt 0 ]; do
    case "$1" in
      "--$name=" | "-$name=") return 0 ;;
      "--$name="* | "-$name="*) printf '%s\n' "${1#*=}"; return 0 ;;
      "--$name" | "-$name") [ $# -gt 1 ] && printf '%s\n' "$2"; return 0 ;;
    esac
    shift
  done
}

: "${RBPLAN_HOST:=0.0.0.0}"
export RBPLAN_HOST

# rbplan-server refuses plaintext on an address other than loopback unless
# --insecure says so. The image's default is plaintext on the container's
# own interfaces, which only a published port (or a pod IP) reaches: allowed
# here, and said on stderr, unless TLS is configured (RBPLAN_TLS_CERT or
# --tls-cert) or RBPLAN_INSECURE / --insecure / --noinsecure decides it.
listen_host=$(flag_value host "$@")
[ -n "$listen_host" ] || listen_host=$RBPLAN_HOST
case "$listen_host" in
  127.* | ::1 | "[::1]" | localhost) loopback=1 ;;
  *) loopback=0 ;;
esac
if [ "$loopback" = 0 ] && [ -z "${RBPLAN_TLS_CERT:-}" ] && [ -z "${RBPLAN_INSECURE:-}" ] &&
  ! has_flag tls_cert "$@" && ! has_flag insecure "$@"; then
  RBPLAN_INSECURE=true
  export RBPLAN_INSECURE
  echo "rbplan-entrypoint: no TLS certificate (RBPLAN_TLS_CERT): serving plaintext on" \
    "$listen_host; publish the port on loopback only, or see docs/SECURITY.md" >&2
fi

# Names only: values may hold anything, newlines included; a name is
# [A-Z0-9_], so the eval below only ever reads a variable.
names=$(env | sed -n 's/^\(RBPLAN_[A-Z0-9_]*\)=.*/\1/p' | sort -u)
for var in $names; do
  case "$var" in
    # RBPLAN_TOKEN is the clients' bearer token ($RBPLAN_TOKEN when --token
    # is not given), never a server setting.
    RBPLAN_ENTRYPOINT_* | RBPLAN_HEALTH_* | RBPLAN_TOKEN) continue ;;
  esac
  eval "is_set=\${$var+x} value=\${$var:-}"
  if [ -z "$is_set" ] || [ -z "$value" ]; then continue; fi
  # Kubernetes' service links for a Service named "rbplan" (RBPLAN_PORT=
  # tcp://10.0.0.1:50051, RBPLAN_SERVICE_HOST, RBPLAN_PORT_50051_TCP_ADDR, ...)
  # or "rbplan-<anything>" (rbplan-redis: RBPLAN_REDIS_SERVICE_HOST,
  # RBPLAN_REDIS_PORT_6379_TCP, ...) are not settings: skip them rather than
  # fail on an unknown flag. No rbplan flag has such a name.
  case "$var=$value" in
    RBPLAN_SERVICE_* | RBPLAN_*_SERVICE_HOST=* | RBPLAN_*_SERVICE_PORT=* | \
      RBPLAN_*_SERVICE_PORT_* | RBPLAN_PORT_[0-9]* | RBPLAN_*_PORT_[0-9]* | \
      *=tcp://* | *=udp://* | *=sctp://*)
      echo "rbplan-entrypoint: ignoring $var (a Kubernetes service link, not a flag)" >&2
      continue
      ;;
  esac
  flag=$(printf '%s' "${var#RBPLAN_}" | tr '[:upper:]' '[:lower:]')
  has_flag "$flag" "$@" && continue
  set -- "$@" "--$flag=$value"
done

# Where the health check finds the server: its host, unless it listens on
# every interface, and its port.
host=$(flag_value host "$@")
port=$(flag_value port "$@")
case "$host" in
  "" | 0.0.0.0 | "::" | "[::]" | "*") host=127.0.0.1 ;;
  *:*) case "$host" in "["*) ;; *) host="[$host]" ;; esac ;;
esac
addr_file=${RBPLAN_HEALTH_ADDR_FILE:-/tmp/rbplan-server.addr}
if ! { printf '%s:%s\n' "$host" "${port:-50051}" >"$addr_file"; } 2>/dev/null; then
  echo "rbplan-entrypoint: cannot write $addr_file; the health check will assume" \
    "127.0.0.1:\${RBPLAN_PORT:-50051}" >&2
fi

if [ "${RBPLAN_ENTRYPOINT_DEBUG:-}" = 1 ]; then
  printf 'rbplan-entrypoint: exec %s' "$server" >&2
  printf ' %s' "$@" >&2
  printf '\n' >&2
fi
# exec: the server is PID 1 and gets SIGTERM itself (graceful shutdown).
exec "$server" "$@"
