#!/usr/bin/env bash
# Runs inside the throwaway container of tests/package/deb_test.sh, as root.
# Environment: DEB (the package file), RBPLAN_VERSION, RBPLAN_PORT (a free
# loopback port on the host network).
set -uo pipefail
failures=0
check() {
  local what=$1
  shift
  if "$@"; then echo "  ok   $what"; else echo "  FAIL $what"; failures=$((failures + 1)); fi
}
absent() { [ ! -e "$1" ]; }
unit=/usr/lib/systemd/system/rbplan-server.service
flags=/etc/rbplan/rbplan-server.flags
programs=(rbplan-server rbplan rbplan-sim rbplan-load rbplan-experiments rbplan-model-check)

export DEBIAN_FRONTEND=noninteractive
# systemd only for systemd-analyze (it does not run here: no PID 1 systemd,
# so the postinst only creates the user, as on a machine without systemd).
apt-get update -qq >/dev/null && apt-get install -y -qq --no-install-recommends "$DEB" systemd \
  >/tmp/apt.log 2>&1 || { tail -30 /tmp/apt.log; echo "apt-get install failed"; exit 1; }
echo "  installed: $(dpkg-query -W -f='${Package} ${Version} ${Status}' rbplan)"
check "package version $RBPLAN_VERSION" test "$(dpkg-query -W -f='${Version}' rbplan)" = "$RBPLAN_VERSION"
for program in "${programs[@]}"; do
  check "$program --version" test "$("$program" --version)" = "$program $RBPLAN_VERSION"
done
check "user rbplan is a system user with no login" \
  sh -c 'u=$(getent passwd rbplan) && [ "$(echo "$u" | cut -d: -f3)" -lt 1000 ] && [ "$(echo "$u" | cut -d: -f7)" = /usr/sbin/nologin ]'
check "$flags is a conffile" sh -c "dpkg-query -W -f='\${Conffiles}' rbplan | grep -q '$flags'"
check "systemd-analyze verify $unit" systemd-analyze verify "$unit"

# Start the server as the unit does: its ExecStart, as its User and Group,
# in its StateDirectory (which systemd would create, owned by that user).
exec_start=$(sed -n 's/^ExecStart=//p' "$unit")
user=$(sed -n 's/^User=//p' "$unit")
group=$(sed -n 's/^Group=//p' "$unit")
check "ExecStart reads the flag file" test "$exec_start" = "/usr/bin/rbplan-server --flagfile=$flags"
# The administrator's edit: a free port (the host network is shared), no metrics.
sed -i "s/^--port=.*/--port=$RBPLAN_PORT/; s/^--metrics_port=.*/--metrics_port=-1/" "$flags"
install -d -o "$user" -g "$group" -m 0750 /var/lib/rbplan
cd /var/lib/rbplan
# shellcheck disable=SC2086
setpriv --reuid="$user" --regid="$group" --init-groups -- $exec_start >/tmp/server.log 2>&1 &
server=$!
address=127.0.0.1:$RBPLAN_PORT
serving=0
for _ in $(seq 1 150); do  # 30 s at most
  if rbplan --server="$address" --deadline=1s health 2>/dev/null | grep -q SERVING; then serving=1; break; fi
  kill -0 "$server" 2>/dev/null || break
  sleep 0.2
done
check "server SERVING on $address (from the flag file)" test "$serving" = 1
check "server runs as $user" sh -c "[ \"\$(awk '/^Uid:/ {print \$2}' /proc/$server/status)\" = \"\$(id -u $user)\" ]"
info=$(rbplan --server="$address" --deadline=5s server-info 2>&1)
check "GetServerInfo: $info" test "$info" = "rbplan-server $RBPLAN_VERSION (rbplan.v1)"
session=$(rbplan --server="$address" --deadline=10s --output=json create --iterations=20 2>&1 |
  sed -n 's/.*"name": *"\(sessions\/[^"]*\)".*/\1/p')
check "create a session ($session)" test -n "$session"
check "plan" sh -c "rbplan --server=$address --deadline=10s plan $session | grep -q action"
kill -TERM "$server"
stopped=1
for _ in $(seq 1 100); do  # 20 s at most: the drain delay plus the grace
  kill -0 "$server" 2>/dev/null || { stopped=0; break; }
  sleep 0.2
done
wait "$server"
code=$?
check "SIGTERM stops it, exit 0 (got $code)" test "$stopped" = 0 -a "$code" = 0
if ((failures)); then echo "-- server log"; tail -20 /tmp/server.log; fi
cd /

# Remove: the programs go, the conffile stays; purge: nothing of rbplan stays.
dpkg -r rbplan >/tmp/dpkg.log 2>&1 || { cat /tmp/dpkg.log; echo "dpkg -r failed"; exit 1; }
for program in "${programs[@]}"; do check "removed: /usr/bin/$program" absent "/usr/bin/$program"; done
check "removed: $unit" absent "$unit"
check "removed: /usr/share/rbplan" absent /usr/share/rbplan
check "kept after remove: $flags (a conffile)" test -f "$flags"
dpkg --purge rbplan >/tmp/dpkg.log 2>&1 || { cat /tmp/dpkg.log; echo "dpkg --purge failed"; exit 1; }
check "purged: /etc/rbplan" absent /etc/rbplan
check "purged: /var/lib/rbplan" absent /var/lib/rbplan
check "purged: user and group rbplan" sh -c '! getent passwd rbplan && ! getent group rbplan'
check "dpkg knows no rbplan" sh -c "! dpkg-query -W -f='\${Status}' rbplan 2>/dev/null | grep -q installed"
leftovers=$(find / -xdev \( -name 'rbplan*' -o -name '*rbplan-server*' \) -not -path '/packages/*' \
  -not -path '/proc/*' -not -path '/in_container.sh' 2>/dev/null | grep -v '^/var/lib/dpkg/\|^/tmp/' || true)
check "no file named rbplan* left (got: ${leftovers:-none})" test -z "$leftovers"

if ((failures)); then
  echo "deb test: $failures check(s) FAILED"
  exit 1
fi
echo "deb test: all checks passed"
