#!/usr/bin/env bash
# A real single-node Slurm for the test suite (issue 16), as root, on a
# Debian 12 machine with no systemd and no cgroups.
#
#   tests/slurm/cluster.sh up STATE_DIR     start it; prints `export SLURM_CONF=...`
#   tests/slurm/cluster.sh down STATE_DIR   stop what `up` started (idempotent)
#   tests/slurm/cluster.sh install          only install the packages if missing
#
# Everything Slurm writes (slurm.conf, state, spool, logs, pid files) lives in
# STATE_DIR; nothing in /etc/slurm is read or written. Outside STATE_DIR it
# touches only the packages (installed if missing), the munge key
# (/etc/munge/munge.key, created if missing) and /run/munge (munged's socket).
# `down` stops only the daemons whose pids `up` recorded in STATE_DIR/pids/,
# after checking each pid still is that daemon. See docs/slurm.md.
set -euo pipefail

die() {
    echo "cluster.sh: $*" >&2
    exit 1
}

usage() {
    echo "usage: $0 up STATE_DIR | down STATE_DIR | install" >&2
    exit 2
}

cmd=${1:-}
if [[ $cmd == install && $# -eq 1 ]]; then
    state=
    aptlog=$(mktemp -t srmr-slurm-apt.XXXXXX)
else
    [[ ($cmd == up || $cmd == down) && $# -eq 2 && -n $2 ]] || usage
    if [[ $cmd == down && ! -d $2 ]]; then
        echo "cluster.sh: no $2: nothing to stop" >&2
        exit 0
    fi
    mkdir -p "$2"
    state=$(cd "$2" && pwd -P)
    aptlog=$state/apt.log
fi
conf=$state/slurm.conf
pids=$state/pids
export SLURM_CONF=$conf

log() { echo "cluster.sh: $*" >&2; }

# --- pid records ------------------------------------------------------------

# is_ours NAME PID: PID is alive and is the daemon NAME that we started
# (slurm daemons: their command line names our slurm.conf).
is_ours() {
    local name=$1 pid=$2 comm cmdline
    [[ $pid =~ ^[0-9]+$ ]] || return 1
    [[ -r /proc/$pid/comm ]] || return 1
    # A zombie (killed, not yet reaped by init) counts as gone.
    [[ $(sed -n 's/^State:[[:space:]]*\(.\).*/\1/p' "/proc/$pid/status" 2>/dev/null) != Z ]] || return 1
    comm=$(cat "/proc/$pid/comm" 2>/dev/null) || return 1
    [[ $comm == "$name" ]] || return 1
    if [[ $name != munged ]]; then
        cmdline=$(tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null) || return 1
        [[ $cmdline == *"$conf"* ]] || return 1
    fi
}

recorded_pid() { cat "$pids/$1" 2>/dev/null || true; }

# alive_ours NAME: the recorded daemon NAME is still running.
alive_ours() {
    local pid
    pid=$(recorded_pid "$1")
    [[ -n $pid ]] && is_ours "$1" "$pid"
}

stop_one() {
    local name=$1 pid i
    pid=$(recorded_pid "$name")
    if [[ -n $pid ]] && is_ours "$name" "$pid"; then
        log "stopping $name (pid $pid)"
        kill -TERM "$pid" 2>/dev/null || true
        for ((i = 0; i < 50; i++)); do
            is_ours "$name" "$pid" || break
            sleep 0.1
        done
        if is_ours "$name" "$pid"; then
            log "$name (pid $pid) ignored TERM; sending KILL"
            kill -KILL "$pid" 2>/dev/null || true
            sleep 0.2
        fi
    elif [[ -n $pid ]]; then
        log "recorded $name pid $pid is gone (or is no longer $name); not killing it"
    fi
    rm -f "$pids/$name"
}

down() {
    # Cancel our cluster's jobs first, so that no slurmstepd outlives slurmd.
    if alive_ours slurmctld && command -v scancel >/dev/null; then
        local jobs i
        jobs=$(timeout 10 squeue -h -o %A 2>/dev/null || true)
        if [[ -n $jobs ]]; then
            # shellcheck disable=SC2086 # one word per job id
            timeout 10 scancel --full --quiet $jobs 2>/dev/null || true
            for ((i = 0; i < 50; i++)); do
                [[ -z $(timeout 5 squeue -h -t R,CG -o %A 2>/dev/null) ]] && break
                sleep 0.1
            done
        fi
    fi
    stop_one slurmd
    stop_one slurmctld
    # Another cluster (another STATE_DIR's) may be using the munged we
    # started: then leave it running rather than break that cluster, and
    # hand its pid record to that cluster's STATE_DIR (if it is one of ours),
    # so that its `down` stops munged in the end.
    local others pid other
    others=$(pgrep -r R,S,D -x 'slurmctld|slurmd' 2>/dev/null || true)
    if [[ -n $others ]] && alive_ours munged; then
        pid=$(recorded_pid munged)
        log "other slurm daemons (pids ${others//$'\n'/ }) may use munged (pid $pid); leaving it running"
        for other in $others; do
            other=$(tr '\0' '\n' <"/proc/$other/cmdline" 2>/dev/null | sed -n '/^-f$/{n;p;q}') || true
            other=$(dirname "${other:-/nonexistent/x}")/pids
            if [[ $other != "$pids" && -d $other && ! -e $other/munged ]]; then
                echo "$pid" >"$other/munged"
                log "handed munged (pid $pid) over to $other"
                break
            fi
        done
        rm -f "$pids/munged"
    fi
    stop_one munged
    # Left behind: the job steps' own processes, if any still run; say so.
    local left
    left=$(pgrep -r R,S,D -x slurmstepd 2>/dev/null || true)
    [[ -z $left ]] || log "note: slurmstepd processes still running (pids: ${left//$'\n'/ })"
    return 0
}

show_logs() {
    local f
    for f in "$state"/log/*.log "$state"/log/*.out /var/log/munge/munged.log; do
        [[ -s $f ]] || continue
        echo "----- tail of $f -----" >&2
        tail -n 20 "$f" >&2 || true
    done
}

# fail MESSAGE: during `up`, print the logs, stop what was started, exit 1.
fail() {
    echo "cluster.sh: $*" >&2
    show_logs
    if [[ $cmd == up ]]; then
        log "stopping what this up started (logs stay in $state/log)"
        down || true
    fi
    exit 1
}

# --- packages ---------------------------------------------------------------

install_packages() {
    local missing=() c
    for c in sbatch slurmctld slurmd munged; do
        command -v "$c" >/dev/null || PATH=$PATH:/usr/sbin:/sbin command -v "$c" >/dev/null || missing+=("$c")
    done
    [[ ${#missing[@]} -gt 0 ]] || return 0
    [[ $(id -u) -eq 0 ]] || die "missing ${missing[*]}; installing slurmctld slurmd slurm-client munge needs root"
    command -v apt-get >/dev/null || die "missing ${missing[*]} and there is no apt-get to install them"
    log "missing ${missing[*]}: installing slurmctld slurmd slurm-client munge"
    local pkgs=(slurmctld slurmd slurm-client munge)
    # Keep the packages' init scripts from starting daemons with their own
    # (absent) /etc/slurm config: a temporary policy-rc.d, only if none exists.
    local policy=/usr/sbin/policy-rc.d made_policy=
    if [[ ! -e $policy ]]; then
        printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod 755 "$policy" && made_policy=1
    fi
    local rc=0
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${pkgs[@]}" \
        >"$aptlog" 2>&1 || rc=$?
    if [[ $rc -ne 0 ]]; then
        log "apt-get install failed; running apt-get update and trying again"
        rc=0
        { DEBIAN_FRONTEND=noninteractive apt-get update -qq &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${pkgs[@]}"; } \
            >>"$aptlog" 2>&1 || rc=$?
    fi
    [[ -z $made_policy ]] || rm -f "$policy"
    if [[ $rc -ne 0 ]]; then
        tail -n 20 "$aptlog" >&2
        die "could not install ${pkgs[*]} (log: $aptlog)"
    fi
}

# --- munge ------------------------------------------------------------------

munge_works() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

start_munge() {
    local key=/etc/munge/munge.key
    id munge >/dev/null 2>&1 || die "no user munge (the munge package creates it)"
    if [[ ! -s $key ]]; then
        log "creating $key"
        install -d -o munge -g munge -m 0700 /etc/munge
        if command -v mungekey >/dev/null; then
            mungekey --create --keyfile="$key" --force
        else
            dd if=/dev/urandom bs=1 count=1024 of="$key" status=none
        fi
    fi
    chown munge:munge "$key"
    chmod 0400 "$key"
    if munge_works; then
        log "munged already running and working; using it"
        return 0
    fi
    install -d -o munge -g munge -m 0755 /run/munge
    install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
    # A stale socket/pid from a dead munged stops a new one from starting.
    local oldpid
    oldpid=$(cat /run/munge/munged.pid 2>/dev/null || true)
    if [[ -n $oldpid ]] && is_ours munged "$oldpid"; then
        fail "a munged (pid $oldpid) is running but does not work (munge -n | unmunge fails); not touching it"
    fi
    rm -f /run/munge/munged.pid
    runuser -u munge -- munged --force >/dev/null 2>&1 </dev/null 9>&- ||
        fail "munged did not start (see /var/log/munge/munged.log)"
    local i
    for ((i = 0; i < 50; i++)); do
        munge_works && break
        sleep 0.1
    done
    munge_works || fail "munged started but munge -n | unmunge fails"
    local pid
    pid=$(cat /run/munge/munged.pid 2>/dev/null || true)
    [[ -n $pid ]] || pid=$(pgrep -u munge -x munged | head -n 1)
    echo "$pid" >"$pids/munged"
    log "started munged (pid $pid)"
}

# --- slurm.conf -------------------------------------------------------------

port_taken() {
    if command -v ss >/dev/null; then
        [[ -n $(ss -Htln "sport = :$1" 2>/dev/null) ]]
    else
        (: >"/dev/tcp/127.0.0.1/$1") 2>/dev/null
    fi
}

write_conf() {
    local host hw cpus boards sockets cores threads mem port=6817
    host=$(hostname -s)
    hw=$(slurmd -C 2>/dev/null | head -n 1) || true
    [[ $hw == NodeName=* ]] || fail "slurmd -C printed no node line: $hw"
    field() { sed -n "s/.*\\b$1=\\([0-9]*\\).*/\\1/p" <<<"$hw"; }
    cpus=$(field CPUs)
    boards=$(field Boards)
    sockets=$(field SocketsPerBoard)
    cores=$(field CoresPerSocket)
    threads=$(field ThreadsPerCore)
    mem=$(field RealMemory)
    sockets=$((${boards:-1} * ${sockets:-1}))
    # Two free ports in a row, 6817/6818 unless taken.
    while port_taken "$port" || port_taken "$((port + 1))"; do
        port=$((port + 10))
        ((port < 7000)) || fail "no free pair of ports in 6817..6999"
    done
    mkdir -p "$state/ctld" "$state/spool" "$state/log" "$state/run"
    cat >"$conf" <<EOF
# Written by tests/slurm/cluster.sh: a one-node test cluster, no cgroups.
ClusterName=srmr-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MailProg=/bin/true
KillWait=5
InactiveLimit=0
MinJobAge=300
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/run/slurmctld.pid
SlurmdPidFile=$state/run/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus Sockets=$sockets CoresPerSocket=$cores ThreadsPerCore=$threads RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    # slurmd reads cgroup.conf beside slurm.conf when present; an empty one
    # keeps it from picking up a global /etc/slurm/cgroup.conf.
    : >"$state/cgroup.conf"
}

# --- daemons ----------------------------------------------------------------

# start_daemon NAME ARGS...: daemonizes, then records the pid from its pid file.
start_daemon() {
    local name=$1 pidfile=$state/run/$1.pid i pid=
    shift
    rm -f "$pidfile"
    "$name" -f "$conf" "$@" </dev/null >>"$state/log/$name.out" 2>&1 9>&- ||
        fail "$name did not start"
    for ((i = 0; i < 100; i++)); do
        pid=$(cat "$pidfile" 2>/dev/null || true)
        [[ -n $pid ]] && is_ours "$name" "$pid" && break
        pid=
        sleep 0.1
    done
    [[ -n $pid ]] || fail "$name wrote no pid file ($pidfile) or died"
    echo "$pid" >"$pids/$name"
    log "started $name (pid $pid)"
}

node_state() { timeout 5 sinfo -h -o %t 2>/dev/null | head -n 1 || true; }

wait_idle() {
    local i st=
    for ((i = 0; i < 120; i++)); do
        st=$(node_state)
        [[ $st == idle ]] && return 0
        alive_ours slurmctld || fail "slurmctld died"
        alive_ours slurmd || fail "slurmd died"
        sleep 0.5
    done
    fail "node not idle after 60 s (sinfo state: '${st:-none}'; reason: $(timeout 5 sinfo -h -R 2>/dev/null || true))"
}

print_env() {
    echo "export SLURM_CONF=$conf" >"$state/env"
    echo "export SLURM_CONF=$conf"
}

up() {
    mkdir -p "$pids"
    # One `up` at a time on this machine (another worktree's test, say), so
    # that two never pick the same ports or both start a munged. Fd 9 is
    # closed for the daemons, so the lock ends with this script.
    if command -v flock >/dev/null; then
        exec 9>/run/lock/srmr-slurm-up.lock
        flock -w 300 9 || die "another cluster.sh up has held /run/lock/srmr-slurm-up.lock for 300 s"
    fi
    install_packages
    PATH=$PATH:/usr/sbin:/sbin
    # Daemons from an earlier `up` on this dir: reuse them if the node is up
    # (idle, or running jobs), otherwise stop them and start afresh.
    if alive_ours slurmctld && alive_ours slurmd && munge_works &&
        [[ $(node_state) =~ ^(idle|mix|alloc|comp)$ ]]; then
        log "reusing the running cluster in $state"
        print_env
        return 0
    fi
    down
    start_munge
    write_conf
    # -c: start without an earlier run's jobs and node states.
    start_daemon slurmctld -c
    start_daemon slurmd
    wait_idle
    log "node $(hostname -s) idle"
    print_env
}

case $cmd in
up) up ;;
install) install_packages && rm -f "$aptlog" ;;
down)
    PATH=$PATH:/usr/sbin:/sbin
    down
    ;;
*) usage ;;
esac
