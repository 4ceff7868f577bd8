#!/bin/sh
# rbplan-healthcheck: the image's HEALTHCHECK. Asks the server's
# grpc.health.v1 service (`rbplan health`, one Check call) and exits 0 only
# on SERVING, 1 otherwise (NOT_SERVING while draining on SIGTERM, no answer,
# ...): Docker reserves every other exit code.
#
#   rbplan-healthcheck [SERVICE]      (default: the server as a whole)
#
# Address, first match: $RBPLAN_HEALTH_ADDR (HOST:PORT; e.g. another
# container waiting for the server: RBPLAN_HEALTH_ADDR=server:50051), the
# file the entrypoint wrote ($RBPLAN_HEALTH_ADDR_FILE, default
# /tmp/rbplan-server.addr), 127.0.0.1:$RBPLAN_PORT, 127.0.0.1:50051.
# RBPLAN_HEALTH_TIMEOUT (default 2s) bounds the call.
#
# Each run opens a new connection: it fails when the port takes no new
# connection (the server out of file descriptors, a dead listener), even while
# existing connections would still be answered.
set -u
service=${1:-}
addr_file=${RBPLAN_HEALTH_ADDR_FILE:-/tmp/rbplan-server.addr}
addr=${RBPLAN_HEALTH_ADDR:-}
if [ -z "$addr" ] && [ -r "$addr_file" ]; then addr=$(head -n 1 "$addr_file"); fi
[ -n "$addr" ] || addr=127.0.0.1:${RBPLAN_PORT:-50051}

# A server with TLS (RBPLAN_TLS_CERT) is asked over TLS: RBPLAN_HEALTH_TLS_CA
# is the CA its certificate chains to (default: the certificate itself, right
# for a self-signed one), and under mutual TLS RBPLAN_HEALTH_TLS_CERT and
# RBPLAN_HEALTH_TLS_KEY are the client certificate the check presents.
set --
if [ -n "${RBPLAN_TLS_CERT:-}" ] || [ -n "${RBPLAN_HEALTH_TLS_CA:-}" ]; then
  set -- "--tls-ca=${RBPLAN_HEALTH_TLS_CA:-$RBPLAN_TLS_CERT}"
  if [ -n "${RBPLAN_HEALTH_TLS_CERT:-}" ]; then
    set -- "$@" "--tls-cert=$RBPLAN_HEALTH_TLS_CERT" "--tls-key=${RBPLAN_HEALTH_TLS_KEY:-}"
  fi
fi

# `rbplan health` exits 0 whenever the call itself succeeds, whatever the
# status: compare the printed status.
status=$(rbplan --server="$addr" --deadline="${RBPLAN_HEALTH_TIMEOUT:-2s}" --output=text \
  "$@" health ${service:+"$service"}) || exit 1
if [ "$status" = SERVING ]; then
  echo "$addr SERVING"
  exit 0
fi
echo "$addr ${status:-no status}" >&2
exit 1
