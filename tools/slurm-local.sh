#!/usr/bin/env bash
# A single-node Slurm cluster on localhost, for CI and for local campaigns (Debian/Ubuntu, root).
#
#   tools/slurm-local.sh start    # install if needed; start munged, slurmctld, slurmd; wait
#   tools/slurm-local.sh status   # sinfo, or "not running" (exit 1)
#   tools/slurm-local.sh stop     # cancel the jobs left, stop the daemons (ok if already stopped)
#
# start installs slurm-wlm and munge with apt-get (quietly, log in the state dir) only when
# slurmctld or munged is missing, creates /etc/munge/munge.key (munge:munge, 0400) only when it
# is missing, and starts munged (as the munge user; an already working munged is reused and then
# left alone by stop), slurmctld and slurmd (as root). It then waits, at most
# TUBESYNTH_SLURM_TIMEOUT seconds, for the node to be idle; on timeout it prints the daemons' log
# tails and exits 1. A second start while the cluster runs does nothing but check it.
#
# Nothing is written into /etc/slurm: the script's own slurm.conf, pid files, spool dirs and logs
# (slurmctld.log, slurmd.log, munged.log, apt.log) all live in the state dir, and the Slurm
# commands find the config through SLURM_CONF (slurmctld, slurmd, sbatch, squeue, scontrol ...
# all honour it), so a real site config is never touched. The only line start prints on stdout
# is `export SLURM_CONF=<state dir>/slurm.conf` (progress goes to stderr), so:
#
#   eval "$(tools/slurm-local.sh start)"
#   sbatch --array=0-7 --wait job.sh    # returns when all 8 tasks ($SLURM_ARRAY_TASK_ID 0..7) have
#                                       # ended; exit code non-zero if any task failed
#   tools/slurm-local.sh stop
#
# The config is one node named `hostname -s` (address 127.0.0.1) in partition `debug` (default,
# no time limit), CPUs = nproc, RealMemory = 90 % of MemTotal, select/cons_tres with CR_Core, no
# cgroups, no accounting. It is rewritten at each start while slurmctld is not running. Two
# settings are there for short jobs: SchedulerParameters=batch_sched_delay=0 (the default 3 s
# between scheduling passes becomes ~2 s), and MinJobAge=4: sbatch --wait polls the job after
# 2 s, 8 s, then every 32 s, but stays at every 2 s when MinJobAge < 8, so it returns about 2 s
# after the last task instead of up to 32 s (8 one-second tasks on 2 CPUs: 10 s instead of 42 s).
# The price: a finished job is forgotten by squeue/scontrol after 4 to ~60 s (there is no
# accounting, so no sacct either); sbatch --wait still sees every task's exit code.
# Job ids and the job records still remembered survive stop/start (state dir slurmctld/);
# remove the state dir, with the cluster stopped, for a clean slate.
#
# stop stops the daemons by their pid files; a slurmd, slurmctld or slurmstepd whose pid file is
# gone is found by its environment (SLURM_CONF=<this state dir>/slurm.conf), so nothing else on
# the machine is ever signalled by name. munged is stopped only if this script started it.
# start and stop need root; status works for any user.
#
# Environment (defaults):
#   TUBESYNTH_SLURM_DIR=/tmp/tubesynth-slurm  state dir (config, pid files, spool, logs); batch
#                                             scripts run from it, so not on a noexec mount
#   TUBESYNTH_SLURM_TIMEOUT=30                seconds start waits for the node to be idle
#   TUBESYNTH_SLURM_CPUS=$(nproc)             CPUs of the node
#   TUBESYNTH_SLURM_MEM_MB=90 % of MemTotal   RealMemory of the node, MB
#   TUBESYNTH_SLURM_MIN_JOB_AGE=4             MinJobAge, s (see above; Slurm's default is 300)
#   TUBESYNTH_SLURM_PORT=6817                 slurmctld port (slurmd uses PORT+1); change it when a
#                                             real Slurm runs on this machine
set -euo pipefail

dir=${TUBESYNTH_SLURM_DIR:-/tmp/tubesynth-slurm}
case $dir in /*) ;; *) dir=$PWD/$dir ;; esac
conf=$dir/slurm.conf
timeout_s=${TUBESYNTH_SLURM_TIMEOUT:-30}
stop_timeout_s=10
port=${TUBESYNTH_SLURM_PORT:-6817}
node=$(hostname -s)
munge_pidfile=/run/munge/munged.pid
munge_mark=$dir/munged.ours   # pid of the munged this script started (stop stops only that one)
export SLURM_CONF=$conf       # the script always talks to its own cluster

log() { printf 'slurm-local: %s\n' "$*" >&2; }
die() { log "error: $*"; exit 1; }
need_root() { [[ $(id -u) -eq 0 ]] || die "$1 needs root"; }

# pid_alive PID NAME: PID is a running process whose command name is NAME.
# A zombie counts as dead (in a container whose pid 1 does not reap, a daemon's exited
# processes can stay zombies for a while or for ever).
pid_alive() {
    local stat
    [[ $1 =~ ^[0-9]+$ && -d /proc/$1 ]] || return 1
    [[ $(cat "/proc/$1/comm" 2>/dev/null) == "$2" ]] || return 1
    stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
    stat=${stat##*) }
    [[ ${stat%% *} != [ZX] ]]
}
# pidfile_pid FILE NAME: print the pid in FILE if that process is a running NAME.
pidfile_pid() {
    local pid
    [[ -r $1 ]] || return 1
    pid=$(head -n1 "$1" 2>/dev/null) || return 1
    pid_alive "$pid" "$2" || return 1
    printf '%s\n' "$pid"
}
# daemon_pid NAME: the pid of our NAME (slurmctld or slurmd), from its pid file or, when that
# is gone, from the environment scan below.
daemon_pid() {
    local pid
    pidfile_pid "$dir/$1.pid" "$1" && return 0
    pid=$(our_procs "$1" | head -n1)
    [[ -n $pid ]] && printf '%s\n' "$pid"
}
ctld_running() { daemon_pid slurmctld >/dev/null; }
slurmd_running() { daemon_pid slurmd >/dev/null; }
munge_works() { command -v munge >/dev/null && munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }
ctld_up() { timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP'; }
node_state() { timeout 5 sinfo -h -N -n "$node" -o %T 2>/dev/null | head -n1; }

# Processes NAME (exact) whose environment has our SLURM_CONF: the daemons and slurmstepds this
# script started, and nothing else (no kill by name).
our_procs() {
    local pid
    for pid in $(pgrep -x "$1" || true); do
        pid_alive "$pid" "$1" || continue
        if { tr '\0' '\n' <"/proc/$pid/environ"; } 2>/dev/null | grep -qxF "SLURM_CONF=$conf"; then
            printf '%s\n' "$pid"
        fi
    done
}

# stop_pid PID NAME: SIGTERM, wait up to stop_timeout_s, then SIGKILL.
stop_pid() {
    local pid=$1 name=$2 i
    pid_alive "$pid" "$name" || return 0
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < stop_timeout_s * 10; i++)); do
        pid_alive "$pid" "$name" || return 0
        sleep 0.1
    done
    log "$name ($pid) still running after ${stop_timeout_s} s, SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
    sleep 0.2
}

show_logs() {
    local f
    for f in munged.log slurmctld.log slurmd.log; do
        [[ -s $dir/$f ]] || continue
        printf '==> %s <==\n' "$dir/$f" >&2
        tail -n 20 "$dir/$f" >&2
    done
}
fail_start() { log "error: $*"; show_logs; log "start failed; logs in $dir"; exit 1; }

install_if_missing() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
        command -v sbatch >/dev/null && command -v munged >/dev/null; then
        return 0
    fi
    command -v apt-get >/dev/null || die "slurmctld/munged missing and no apt-get to install them"
    log "installing slurm-wlm and munge with apt-get (log: $dir/apt.log)"
    if ! { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends slurm-wlm munge; } >"$dir/apt.log" 2>&1; then
        tail -n 20 "$dir/apt.log" >&2
        die "apt-get install slurm-wlm munge failed (log: $dir/apt.log)"
    fi
}

ensure_munge_key() {
    local key=/etc/munge/munge.key
    [[ -s $key ]] && return 0
    log "creating $key"
    install -d -o munge -g munge -m 0700 /etc/munge
    if command -v mungekey >/dev/null; then
        mungekey --create --keyfile="$key" >/dev/null
    elif command -v create-munge-key >/dev/null; then
        create-munge-key -f >/dev/null
    else
        (umask 077 && dd if=/dev/urandom of="$key" bs=1 count=1024 status=none)
    fi
    chown munge:munge "$key"
    chmod 0400 "$key"
}

start_munged() {
    local i
    if munge_works; then
        return 0   # ours from an earlier start, or a munged this script did not start
    fi
    install -d -o munge -g munge -m 0755 /run/munge
    install -o munge -g munge -m 0640 /dev/null "$dir/munged.log.new"
    [[ -e $dir/munged.log ]] && cat "$dir/munged.log" >>"$dir/munged.log.new"
    mv -f "$dir/munged.log.new" "$dir/munged.log"
    log "starting munged"
    if command -v runuser >/dev/null; then
        runuser -u munge -- /usr/sbin/munged --log-file="$dir/munged.log" ||
            fail_start "munged did not start"
    else
        su -s /bin/sh munge -c "/usr/sbin/munged --log-file=$(printf %q "$dir/munged.log")" ||
            fail_start "munged did not start"
    fi
    for ((i = 0; i < 100; i++)); do
        munge_works && break
        sleep 0.1
    done
    munge_works || fail_start "munged started but 'munge -n | unmunge' fails"
    head -n1 "$munge_pidfile" >"$munge_mark" 2>/dev/null || true
}

write_conf() {
    local cpus mem tmp min_job_age=${TUBESYNTH_SLURM_MIN_JOB_AGE:-4}
    cpus=${TUBESYNTH_SLURM_CPUS:-$(nproc)}
    mem=${TUBESYNTH_SLURM_MEM_MB:-$(awk '/^MemTotal:/ {m = int($2 / 1024 * 0.9); print (m > 1 ? m : 1)}' /proc/meminfo)}
    tmp=$conf.tmp
    cat >"$tmp" <<EOF
# Written by tools/slurm-local.sh; rewritten at each start. Use with SLURM_CONF=$conf
ClusterName=local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CryptoType=crypto/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
KillWait=5
InactiveLimit=0
MinJobAge=$min_job_age
SchedulerParameters=batch_sched_delay=0
MailProg=/bin/true
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
StateSaveLocation=$dir/slurmctld
SlurmdSpoolDir=$dir/slurmd
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
    mv -f "$tmp" "$conf"
}

cmd_start() {
    local state resumed=0 t0=${EPOCHREALTIME:-$SECONDS}
    need_root start
    install -d -m 0755 "$dir" "$dir/slurmctld" "$dir/slurmd"
    install_if_missing
    ensure_munge_key
    start_munged
    local deadline=$((SECONDS + timeout_s))
    if ! ctld_running; then
        write_conf
        log "starting slurmctld"
        slurmctld || fail_start "slurmctld did not start"
    fi
    until ctld_up; do
        ((SECONDS < deadline)) || fail_start "slurmctld not answering 'scontrol ping' after ${timeout_s} s"
        ctld_running || fail_start "slurmctld exited"
        sleep 0.5
    done
    if ! slurmd_running; then
        log "starting slurmd"
        slurmd || fail_start "slurmd did not start"
    fi
    while :; do
        state=$(node_state || true)
        case $state in
            idle | mixed | allocated | completing) break ;;
            down | drained | draining) # no "*": slurmd answers, but the node was left down or drained
                if ((!resumed)); then
                    resumed=1
                    log "node $node is $state, resuming it"
                    scontrol update NodeName="$node" State=RESUME >/dev/null 2>&1 || true
                fi ;;
        esac
        ((SECONDS < deadline)) || fail_start "node $node not idle after ${timeout_s} s (state: ${state:-none})"
        slurmd_running || fail_start "slurmd exited"
        sleep 0.5
    done
    log "up in $(awk -v a="$t0" -v b="${EPOCHREALTIME:-$SECONDS}" 'BEGIN {printf "%.1f", b - a}') s:" \
        "node $node $state, partition debug, logs in $dir"
    printf 'export SLURM_CONF=%q\n' "$conf"
}

cmd_stop() {
    local pid ids name i
    need_root stop
    if [[ -r $conf ]] && ctld_running && ctld_up; then
        mapfile -t ids < <(timeout 5 squeue -h -o %F 2>/dev/null | sort -u)
        if ((${#ids[@]})); then
            log "cancelling ${#ids[@]} job(s)"
            timeout 10 scancel "${ids[@]}" 2>/dev/null || true
            for ((i = 0; i < stop_timeout_s * 2; i++)); do
                [[ -z $(timeout 5 squeue -h -o %i 2>/dev/null) ]] && break
                sleep 0.5
            done
        fi
    fi
    for name in slurmd slurmctld; do
        if pid=$(daemon_pid "$name"); then log "stopping $name ($pid)"; stop_pid "$pid" "$name"; fi
    done
    # Whatever is left with our SLURM_CONF (a second copy, an orphaned job step).
    for name in slurmd slurmctld slurmstepd; do
        for pid in $(our_procs "$name"); do
            log "stopping $name ($pid, left over)"
            stop_pid "$pid" "$name"
        done
    done
    if [[ -r $munge_mark ]]; then
        pid=$(head -n1 "$munge_mark" 2>/dev/null || true)
        if pid_alive "$pid" munged; then log "stopping munged"; stop_pid "$pid" munged; fi
        rm -f "$munge_mark"
    fi
    rm -f "$dir/slurmd.pid" "$dir/slurmctld.pid"
    log "stopped"
}

cmd_status() {
    if [[ -r $conf ]] && ctld_running && ctld_up; then
        sinfo
        slurmd_running || { log "slurmd is not running"; return 1; }
    else
        echo "slurm-local: not running (state dir $dir)"
        return 1
    fi
}

case ${1:-} in
    start) cmd_start ;;
    stop) cmd_stop ;;
    status) cmd_status ;;
    *) printf 'usage: %s start|stop|status\n' "$0" >&2; exit 2 ;;
esac
