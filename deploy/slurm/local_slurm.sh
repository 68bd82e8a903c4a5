#!/usr/bin/env bash
# A throwaway single-node Slurm (munged + slurmctld + slurmd) for CI and for trying the worker array
# on one machine, on Debian without systemd, as root:
#
#   deploy/slurm/local_slurm.sh start    install slurm-wlm + munge if missing, start the daemons,
#                                        wait for the node to be idle, print SLURM_CONF=...
#   deploy/slurm/local_slurm.sh stop     cancel what is queued, stop the daemons this script started
#   deploy/slurm/local_slurm.sh status   exit 0 when our controller answers and the node is up
#
# Everything lives under SOWSIM_SLURM_DIR (default /run/sowsim-slurm): slurm.conf, state, spool,
# logs and the pids of what we started. /etc/slurm is never written, so a host's own Slurm
# configuration is left alone; clients find ours through SLURM_CONF (printed by start, and the
# file $SOWSIM_SLURM_DIR/env). stop signals only the pids recorded here, after checking each is
# still the daemon we started; nothing is killed by name.
#
# Environment: SOWSIM_SLURM_DIR, SOWSIM_SLURM_WAIT_S (default 60: node idle), SOWSIM_SLURM_PORT
# (slurmctld port, default 6817; slurmd uses the next one), SOWSIM_SLURM_NO_INSTALL=1.
#
# Facts this relies on (Debian bookworm, slurm-wlm 22.05 + munge 0.5.15, measured by the project's
# ops notes): packages start nothing where policy-rc.d forbids it (without one, munge's postinst
# starts munged through /etc/init.d, which start() then uses and stop() leaves alone, and
# slurmctld/slurmd's init scripts start nothing without /etc/slurm/slurm.conf; deploy/README.md
# says how that was checked), /run/munge is made by systemd only, munged refuses
# to run as root, NodeName must be `hostname -s` and its CPUs/memory what `slurmd -C` detects (more
# drains the node), no cgroup plugins without a delegated hierarchy, CR_Core (CR_Core_Memory without
# DefMemPerCPU charges every job the whole node), batch_sched_delay=0 + bf_interval=1 start jobs each
# second instead of every 3 s, and a PID 1 that is not an init leaves stopped daemons as zombies.
set -euo pipefail

base=${SOWSIM_SLURM_DIR:-/run/sowsim-slurm}
conf=$base/slurm.conf
wait_s=${SOWSIM_SLURM_WAIT_S:-60}
ctld_port=${SOWSIM_SLURM_PORT:-6817}
slurmd_port=$((ctld_port + 1))
export SLURM_CONF=$conf

t0=$(date +%s.%N)
say() { echo "local_slurm [$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s]: $*" >&2; }
fail() {
  say "error: $*"
  exit 1
}

# A pid counts as running only when it is not a zombie: without an init as PID 1 a daemon that
# exited may stay <defunct> for a long time, and kill -0 would still succeed.
alive() {
  local state
  state=$(awk '{ sub(/^.*\) /, ""); print $1 }' "/proc/$1/stat" 2>/dev/null) || return 1
  [ -n "$state" ] && [ "$state" != Z ] && [ "$state" != X ]
}
# ours NAME: the pid we recorded for NAME, if that process is alive and still called NAME.
ours() {
  local file=$base/$1.pid pid
  [ -s "$file" ] || return 1
  pid=$(tr -cd '0-9' <"$file")
  [ -n "$pid" ] && alive "$pid" && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$1" ] || return 1
  echo "$pid"
}
poll() { # poll SECONDS COMMAND...: until COMMAND succeeds, every 0.2 s
  local until_s=$(($(date +%s) + $1))
  shift
  while ! "$@" >/dev/null 2>&1; do
    [ "$(date +%s)" -lt "$until_s" ] || return 1
    sleep 0.2
  done
}
# munge(1) retries a dead socket for about a minute; a bounded probe keeps a restart quick.
munge_works() { timeout 5 munge -n </dev/null 2>/dev/null | timeout 5 unmunge >/dev/null 2>&1; }
# A munged is running when the pid file it writes names a live process called munged.
munged_running() {
  local pid
  [ -r /run/munge/munged.pid ] || return 1
  pid=$(tr -cd '0-9' </run/munge/munged.pid)
  [ -n "$pid" ] && alive "$pid" && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = munged ]
}
# Without its configuration file scontrol spends a minute looking for a controller through DNS
# (configless mode) before it gives up.
controller_up() { [ -s "$conf" ] && timeout 10 scontrol ping 2>/dev/null | grep -q 'is UP'; }
node_idle() { [ "$(sinfo -h -N -o %T 2>/dev/null | head -1)" = idle ]; }

stop_pid() { # stop_pid NAME: TERM, up to 10 s, then KILL, only for a process we started
  local pid
  if pid=$(ours "$1"); then
    say "stopping $1 (pid $pid)"
    kill -TERM "$pid" 2>/dev/null || true
    local i
    for i in $(seq 50); do
      alive "$pid" || break
      sleep 0.2
    done
    if alive "$pid"; then
      say "$1 did not exit in 10 s: SIGKILL"
      kill -KILL "$pid" 2>/dev/null || true
    fi
  fi
  rm -f "$base/$1.pid"
}

write_conf() {
  local node=$1 hw=$2
  cat <<EOF
# Written by deploy/slurm/local_slurm.sh: one node, no cgroups, no accounting daemon.
ClusterName=sowsim-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
MailProg=/bin/true
StateSaveLocation=$base/ctld-state
SlurmdSpoolDir=$base/slurmd-spool
SlurmctldPidFile=$base/slurmctld.daemon.pid
SlurmdPidFile=$base/slurmd.daemon.pid
SlurmctldLogFile=$base/slurmctld.log
SlurmdLogFile=$base/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
# sacct needs slurmdbd; the completion log gives each job's end state and exit code without it.
JobCompType=jobcomp/filetxt
JobCompLoc=$base/jobcomp.log
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0,bf_interval=1
MinJobAge=10
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$node NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
  [ "$(id -u)" -eq 0 ] || fail "needs root (munged, slurmd and the state under $base)"
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    [ "${SOWSIM_SLURM_NO_INSTALL:-0}" = 1 ] && fail "slurm-wlm or munge is not installed"
    say "installing slurm-wlm and munge (Debian)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null ||
      { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null; } ||
      fail "apt-get could not install slurm-wlm munge"
  fi
  install -d -m 0755 "$base"
  if controller_up && ours slurmctld >/dev/null && ours slurmd >/dev/null; then
    say "already running"
    echo "SLURM_CONF=$conf"
    return 0
  fi

  # munge: Debian's postinst makes the key; a machine without it gets a fresh one.
  if [ ! -s /etc/munge/munge.key ]; then
    install -d -o munge -g munge -m 0700 /etc/munge
    mungekey --create --keyfile=/etc/munge/munge.key
  fi
  chown munge:munge /etc/munge /etc/munge/munge.key
  chmod 0700 /etc/munge
  chmod 0600 /etc/munge/munge.key
  install -d -o munge -g munge -m 0755 /run/munge
  install -d -o munge -g munge -m 0700 /var/log/munge
  install -d -o munge -g munge -m 0711 /var/lib/munge
  if munged_running && munge_works; then
    say "using the munged already running"
  else
    runuser -u munge -- /usr/sbin/munged
    poll 10 munge_works || fail "munged did not answer within 10 s (see /var/log/munge/munged.log)"
    say "munged started"
    cp /run/munge/munged.pid "$base/munged.pid"
  fi

  local node hw
  node=$(hostname -s)
  getent hosts "$node" >/dev/null || fail "hostname '$node' does not resolve (add it to /etc/hosts)"
  hw=$(slurmd -C | head -1 | sed 's/^NodeName=[^ ]* //')
  [ -n "$hw" ] || fail "slurmd -C reported no hardware"
  write_conf "$node" "$hw" >"$conf.new"
  mv "$conf.new" "$conf"
  chmod 0644 "$conf"
  install -d -o slurm -g slurm -m 0755 "$base/ctld-state"
  install -d -m 0755 "$base/slurmd-spool"
  : >"$base/jobcomp.log"
  chown slurm:slurm "$base/jobcomp.log"
  # slurmctld writes its log as the slurm user.
  touch "$base/slurmctld.log" && chown slurm:slurm "$base/slurmctld.log"
  chmod 0755 "$base"

  stop_pid slurmd
  stop_pid slurmctld
  # -c: a clean controller state each start (job ids from 1, no jobs of an earlier run).
  slurmctld -c -f "$conf"
  poll 5 test -s "$base/slurmctld.daemon.pid" || fail "slurmctld wrote no pid file; $(tail -5 "$base/slurmctld.log")"
  cp "$base/slurmctld.daemon.pid" "$base/slurmctld.pid"
  poll 30 controller_up || fail "slurmctld does not answer; $(tail -20 "$base/slurmctld.log")"
  say "slurmctld answers"
  slurmd -f "$conf"
  poll 5 test -s "$base/slurmd.daemon.pid" || fail "slurmd wrote no pid file; $(tail -5 "$base/slurmd.log")"
  cp "$base/slurmd.daemon.pid" "$base/slurmd.pid"
  if ! poll "$wait_s" node_idle; then
    sinfo -R >&2 || true
    tail -20 "$base/slurmctld.log" "$base/slurmd.log" >&2 || true
    fail "node $node is '$(sinfo -h -N -o %T 2>/dev/null | head -1)', not idle, after ${wait_s} s"
  fi
  echo "SLURM_CONF=$conf" >"$base/env"
  say "node $node idle ($hw)"
  echo "SLURM_CONF=$conf"
}

stop() {
  [ -d "$base" ] || return 0
  if ours slurmctld >/dev/null && controller_up; then
    local ids
    ids=$(squeue -h -o %A 2>/dev/null || true)
    if [ -n "$ids" ]; then
      say "cancelling $(echo "$ids" | wc -l) job(s)"
      # shellcheck disable=SC2086 # one id per word
      scancel $ids 2>/dev/null || true
      poll 15 bash -c '[ -z "$(squeue -h -o %A 2>/dev/null)" ]' || say "jobs still listed after 15 s"
    fi
  fi
  stop_pid slurmd
  stop_pid slurmctld
  stop_pid munged
}

case "${1:-}" in
start) start ;;
stop) stop ;;
status) controller_up && [ -n "$(sinfo -h -N -o %T 2>/dev/null)" ] ;;
*)
  sed -n '2,12p' "$0" >&2
  exit 2
  ;;
esac
