"""A one-node SLURM cluster (munged, slurmctld, slurmd) in a temporary folder.

Everything it writes (slurm.conf, state, spool, logs, the munge socket) lives in one folder,
on free ports, so it does not touch a system SLURM. It needs root (SlurmUser=root, slurmd),
the Debian packages ``slurm-wlm`` and ``munge`` and the user ``munge``; :func:`unavailable`
says which of these is missing.

Clients find the cluster through ``SLURM_CONF``, and through ``DIR/bin`` first on ``PATH``
(:attr:`SlurmCluster.env`): one wrapper per client command that sets ``SLURM_CONF`` itself,
because the job-step side of snakemake-executor-plugin-slurm starts its inner ``srun`` with
every ``SLURM_*`` variable but the job's identity removed (a real cluster keeps slurm.conf at
the default path, so it needs no variable).

    python tests/slurm_cluster.py up DIR     # start; prints the SLURM_CONF to export
    python tests/slurm_cluster.py down DIR   # stop the daemons `up` started (by their pids)
"""

from __future__ import annotations

import argparse
import json
import os
import pwd
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

DAEMONS = ("munged", "slurmctld", "slurmd")
CLIENTS = ("sbatch", "srun", "squeue", "scontrol", "sinfo", "scancel", "sacct")
MUNGE_KEY = Path("/etc/munge/munge.key")


def unavailable() -> str | None:
    """Why a one-node cluster cannot be started here, or None when it can."""
    if sys.platform != "linux":
        return f"SLURM test cluster needs Linux, this is {sys.platform}"
    if os.geteuid() != 0:
        return "SLURM test cluster needs root (slurmd, SlurmUser=root)"
    missing = [name for name in (*DAEMONS, *CLIENTS) if shutil.which(name) is None
               and not Path("/usr/sbin", name).is_file()]
    if missing:
        return f"SLURM not installed (apt-get install slurm-wlm munge): no {', '.join(missing)}"
    try:
        pwd.getpwnam("munge")
    except KeyError:
        return "no user 'munge' (apt-get install munge)"
    return None


def _binary(name: str, skip: Path | None = None) -> str:
    """The real program ``name`` on PATH (or in /usr/sbin), never a wrapper inside ``skip``."""
    dirs = [d for d in os.environ.get("PATH", "").split(os.pathsep)
            if d and (skip is None or Path(d).resolve() != skip.resolve())]
    return shutil.which(name, path=os.pathsep.join(dirs)) or str(Path("/usr/sbin", name))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("", 0))
        return s.getsockname()[1]


def _available_mb() -> int:
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemAvailable:"):
            return int(line.split()[1]) // 1024
    raise RuntimeError("no MemAvailable in /proc/meminfo")


def ensure_munge_key(key: Path = MUNGE_KEY) -> None:
    """Create munge's key (1024 random bytes, owned by munge, mode 0400) if it is missing."""
    if key.is_file():
        return
    user = pwd.getpwnam("munge")
    key.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    os.chown(key.parent, user.pw_uid, user.pw_gid)
    tmp = key.with_suffix(".tmp")
    tmp.write_bytes(os.urandom(1024))
    os.chown(tmp, user.pw_uid, user.pw_gid)
    tmp.chmod(0o400)
    tmp.replace(key)


def slurm_conf(root: Path, host: str, cpus: int, memory_mb: int, ports: tuple[int, int]) -> str:
    """The slurm.conf of a one-node cluster whose files all live under ``root``."""
    return "\n".join([
        "ClusterName=chuteflowtest",
        f"SlurmctldHost={host}",
        f"SlurmctldPort={ports[0]}",
        f"SlurmdPort={ports[1]}",
        "SlurmUser=root",
        "SlurmdUser=root",
        "AuthType=auth/munge",
        "CredType=cred/munge",
        f"AuthInfo=socket={root / 'munge' / 'munge.socket'}",
        "MpiDefault=none",
        "ProctrackType=proctrack/linuxproc",
        "TaskPlugin=task/none",
        "SelectType=select/cons_tres",
        "SelectTypeParameters=CR_CPU_Memory",
        "DefMemPerCPU=500",
        "SchedulerType=sched/backfill",
        "AccountingStorageType=accounting_storage/none",
        "JobAcctGatherType=jobacct_gather/none",
        "JobCompType=jobcomp/none",
        # finished jobs stay visible to squeue for 5 minutes: the status check uses squeue
        "MinJobAge=300",
        "ReturnToService=2",
        "SlurmctldTimeout=30",
        "SlurmdTimeout=30",
        f"StateSaveLocation={root / 'state'}",
        f"SlurmdSpoolDir={root / 'spool'}",
        f"SlurmctldPidFile={root / 'slurmctld.pid'}",
        f"SlurmdPidFile={root / 'slurmd.pid'}",
        f"SlurmctldLogFile={root / 'log' / 'slurmctld.log'}",
        f"SlurmdLogFile={root / 'log' / 'slurmd.log'}",
        f"NodeName={host} CPUs={cpus} RealMemory={memory_mb} State=UNKNOWN",
        "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP",
        "",
    ])


class SlurmCluster:
    """munged, slurmctld and slurmd started in the foreground under ``root``; pids in pids.json."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self.conf = self.root / "slurm.conf"
        self.host = socket.gethostname().split(".")[0]
        self._procs: dict[str, subprocess.Popen] = {}

    @property
    def bin(self) -> Path:
        return self.root / "bin"

    @property
    def env(self) -> dict[str, str]:
        """The variables a SLURM client (and a job's inner srun) needs to reach this cluster."""
        return {"SLURM_CONF": str(self.conf),
                "PATH": f"{self.bin}{os.pathsep}{os.environ.get('PATH', '')}"}

    def client_env(self) -> dict[str, str]:
        env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "SBATCH_"))}
        env.update(self.env)
        return env

    def start(self, timeout: float = 60.0) -> None:
        """Start the three daemons and wait until `srun -n1 hostname` answers."""
        reason = unavailable()
        if reason:
            raise RuntimeError(reason)
        ensure_munge_key()
        self.root.mkdir(parents=True, exist_ok=True)
        self.root.chmod(0o755)  # the munge user must reach its socket folder
        for sub in ("state", "spool", "log"):
            (self.root / sub).mkdir(exist_ok=True)
        munge_dir = self.root / "munge"
        munge_dir.mkdir(exist_ok=True)
        user = pwd.getpwnam("munge")
        os.chown(munge_dir, user.pw_uid, user.pw_gid)
        munge_dir.chmod(0o711)  # munged: execute for all on the socket folder, write for none
        cpus = min(2, os.cpu_count() or 1)
        memory = max(1000, min(_available_mb() // 2, 16000))
        self.conf.write_text(slurm_conf(self.root, self.host, cpus, memory,
                                        (_free_port(), _free_port())))
        self._write_client_wrappers()
        self._launch("munged", [
            "setpriv", "--reuid=munge", "--regid=munge", "--init-groups",
            _binary("munged"), "--foreground",
            f"--socket={munge_dir / 'munge.socket'}", f"--log-file={munge_dir / 'munged.log'}",
            f"--pid-file={munge_dir / 'munged.pid'}", f"--seed-file={munge_dir / 'munged.seed'}",
        ])
        self._wait(lambda: (munge_dir / "munge.socket").exists(), timeout, "munged's socket")
        self._launch("slurmctld", [_binary("slurmctld"), "-D", "-i", "-f", str(self.conf)])
        self._wait(lambda: self._ok("scontrol", "ping"), timeout, "slurmctld")
        self._launch("slurmd", [_binary("slurmd"), "-D", "-f", str(self.conf)])
        self._wait(lambda: self._node_state() in {"idle", "mixed", "allocated"}, timeout,
                   "the node to register")
        answer = self.run("srun", "-n1", "hostname", timeout=timeout)
        if answer.returncode != 0 or not answer.stdout.strip():
            raise RuntimeError(f"srun -n1 hostname failed: {answer.stderr}\n{self.logs()}")

    def run(self, *args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
        """Run a SLURM client command against this cluster."""
        return subprocess.run(list(args), env=self.client_env(), capture_output=True,
                              text=True, timeout=timeout)

    def stop(self) -> None:
        """Cancel every job, then stop the daemons this cluster started, newest first."""
        pids = self._pids()
        if pids.get("slurmctld"):
            try:
                self.run("scancel", "--full", "--user", "root", timeout=10)
            except (OSError, subprocess.TimeoutExpired):
                pass
        for name in reversed(DAEMONS):
            pid = pids.pop(name, None)
            if pid:
                _terminate(pid)
            self._write_pids(pids)

    def logs(self, tail: int = 30) -> str:
        """The last lines of every daemon log, for an error message."""
        parts = []
        for log in sorted(self.root.glob("log/*")):
            try:
                lines = log.read_text(errors="replace").splitlines()[-tail:]
            except OSError:
                continue
            parts.append(f"--- {log.name}\n" + "\n".join(lines))
        return "\n".join(parts)

    def __enter__(self) -> SlurmCluster:
        try:
            self.start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _write_client_wrappers(self) -> None:
        self.bin.mkdir(exist_ok=True)
        for name in CLIENTS:
            wrapper = self.bin / name
            real = _binary(name, self.bin)
            wrapper.write_text(f'#!/bin/sh\nSLURM_CONF="{self.conf}" exec {real} "$@"\n')
            wrapper.chmod(0o755)

    def _launch(self, name: str, argv: list[str]) -> None:
        log = open(self.root / "log" / f"{name}.out", "ab")  # noqa: SIM115 (the daemon owns it)
        proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=self.client_env(),
                                start_new_session=True)
        log.close()
        self._procs[name] = proc
        pids = self._pids()
        pids[name] = proc.pid
        self._write_pids(pids)

    def _pids(self) -> dict[str, int]:
        path = self.root / "pids.json"
        return json.loads(path.read_text()) if path.is_file() else {}

    def _write_pids(self, pids: dict[str, int]) -> None:
        if not self.root.is_dir():  # removed under a running cluster: nothing to record
            return
        tmp = self.root / "pids.json.tmp"
        tmp.write_text(json.dumps(pids))
        tmp.replace(self.root / "pids.json")

    def _ok(self, *args: str) -> bool:
        try:
            return self.run(*args, timeout=10).returncode == 0
        except subprocess.TimeoutExpired:
            return False

    def _node_state(self) -> str:
        try:
            out = self.run("sinfo", "-h", "-N", "-o", "%t", timeout=10).stdout
        except subprocess.TimeoutExpired:
            return ""
        return out.strip().rstrip("*~#!%$@^-")

    def _wait(self, ready, timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not ready():
            dead = [name for name, proc in self._procs.items() if proc.poll() is not None]
            if dead:
                raise RuntimeError(f"{', '.join(dead)} exited while waiting for {what}\n"
                                   f"{self.logs()}")
            if time.monotonic() > deadline:
                raise RuntimeError(f"timed out after {timeout:g} s waiting for {what}\n"
                                   f"{self.logs()}")
            time.sleep(0.5)


def _terminate(pid: int, grace: float = 10.0) -> None:
    """SIGTERM one daemon's process group (it leads its own session), SIGKILL after grace."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(pid, sig)
        except ProcessLookupError:
            return
        deadline = time.monotonic() + grace
        while time.monotonic() < deadline:
            try:
                done, _ = os.waitpid(pid, os.WNOHANG)
            except ChildProcessError:  # not our child (the `down` command): poll it
                done = 0 if _alive(pid) else pid
            if done:
                return
            time.sleep(0.2)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=["up", "down"])
    parser.add_argument("root", type=Path, help="folder for the cluster's files")
    args = parser.parse_args(argv)
    cluster = SlurmCluster(args.root.resolve())
    if args.action == "down":
        cluster.stop()
        return 0
    reason = unavailable()
    if reason:
        print(reason, file=sys.stderr)
        return 2
    try:
        cluster.start()
    except BaseException:
        cluster.stop()  # a half-started cluster leaves no daemon behind
        raise
    print(f"export SLURM_CONF={cluster.conf}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
