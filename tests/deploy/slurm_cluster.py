"""A one-node Slurm cluster in a temporary directory, for tests.

munged, slurmctld and slurmd run in the foreground as children of this
process (no systemd), with a munge key, a slurm.conf and every state and log
file under `root`; stop() ends them by PID. Needs root (slurmd runs job
steps as the submitting user) and Debian's slurm-wlm and munge.

    with SlurmCluster(tmp) as cluster:
        job = cluster.sbatch(["--cpus-per-task=2", script], env)
        cluster.wait_state(job, {"RUNNING"})
"""
import os
import shutil
import signal
import socket
import subprocess
import time

BINARIES = ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "scontrol",
            "sinfo"]


def missing_binaries():
    return [b for b in BINARIES
            if shutil.which(b) is None and not os.path.exists(f"/usr/sbin/{b}")]


def _which(name):
    return shutil.which(name) or f"/usr/sbin/{name}"


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class SlurmCluster:
    def __init__(self, root, cpus=2, node="tapsimnode"):
        self.root = root
        self.cpus = cpus
        self.node = node
        self.procs = []
        self.conf = os.path.join(root, "slurm.conf")
        self.munge_socket = os.path.join(root, "munge", "munge.socket")
        self.env = dict(os.environ, SLURM_CONF=self.conf)

    # --- start and stop ---

    def __enter__(self):
        try:
            self.start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc):
        self.stop()

    def start(self):
        for d in ("munge", "ctld", "d", "log"):
            os.makedirs(os.path.join(self.root, d), exist_ok=True)
        os.chmod(os.path.join(self.root, "munge"), 0o711)  # the socket: reachable
        key = os.path.join(self.root, "munge", "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        self._write_conf()
        m = os.path.join(self.root, "munge")
        self._spawn("munged", [_which("munged"), "--foreground", "--force",
                               f"--socket={self.munge_socket}", f"--key-file={key}",
                               f"--pid-file={m}/munged.pid", f"--log-file={m}/munged.log",
                               f"--seed-file={m}/munged.seed"])
        self._wait_for(lambda: os.path.exists(self.munge_socket), "munged's socket")
        self._spawn("slurmctld", [_which("slurmctld"), "-D", "-i", "-f", self.conf])
        self._wait_for(lambda: self._run(["scontrol", "ping"], check=False).stdout.find("UP") >= 0,
                       "slurmctld")
        self._spawn("slurmd", [_which("slurmd"), "-D", "-N", self.node, "-f", self.conf])
        self._wait_for(self._node_idle, f"node {self.node} IDLE")

    def stop(self):
        # Jobs first, while the daemons can still end them.
        if any(name == "slurmctld" for name, _ in self.procs):
            self._run(["scancel", "--full", "--user=root"], check=False)
            deadline = time.time() + 20
            while time.time() < deadline and self.queue():
                time.sleep(0.5)
        for name, proc in reversed(self.procs):
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
                try:
                    proc.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
        self.procs = []

    def _spawn(self, name, argv):
        log = open(os.path.join(self.root, "log", f"{name}.out"), "wb")
        self.procs.append((name, subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                                  env=self.env)))

    def _wait_for(self, ready, what, timeout=60):
        deadline = time.time() + timeout
        while time.time() < deadline:
            for name, proc in self.procs:
                if proc.poll() is not None:
                    raise RuntimeError(f"{name} exited ({proc.returncode}) while waiting for "
                                       f"{what}:\n{self.logs()}")
            if ready():
                return
            time.sleep(0.3)
        raise RuntimeError(f"timed out waiting for {what}:\n{self.logs()}")

    def _node_idle(self):
        out = self._run(["sinfo", "-h", "-N", "-o", "%T"], check=False).stdout
        return "idle" in out

    def _write_conf(self):
        r = self.root
        conf = f"""ClusterName=tapsimtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort={_free_port()}
SlurmdPort={_free_port()}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.munge_socket}
StateSaveLocation={r}/ctld
SlurmdSpoolDir={r}/d
SlurmctldPidFile={r}/ctld/slurmctld.pid
SlurmdPidFile={r}/d/slurmd.pid
SlurmctldLogFile={r}/log/slurmctld.log
SlurmdLogFile={r}/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
KillWait=30
MinJobAge=300
InactiveLimit=0
Waittime=0
NodeName={self.node} NodeAddr=127.0.0.1 NodeHostname={socket.gethostname()} CPUs={self.cpus} State=UNKNOWN
PartitionName=test Nodes={self.node} Default=YES MaxTime=INFINITE State=UP
"""
        with open(self.conf, "w") as f:
            f.write(conf)

    # --- using it ---

    def _run(self, argv, check=True, env=None, cwd=None):
        return subprocess.run(argv, capture_output=True, text=True, check=check,
                              env=env or self.env, cwd=cwd, timeout=60)

    def sbatch(self, args, env=None, cwd=None):
        """Submits; returns the job id."""
        out = self._run(["sbatch", "--parsable"] + args,
                        env=dict(env or os.environ, SLURM_CONF=self.conf), cwd=cwd).stdout
        return out.strip().split(";")[0]

    def queue(self):
        """{job id: state} of every job slurmctld still lists as pending or running."""
        out = self._run(["squeue", "-h", "-o", "%i %T"], check=False).stdout
        jobs = {}
        for line in out.splitlines():
            parts = line.split()
            if len(parts) == 2:
                jobs[parts[0]] = parts[1]
        return jobs

    def job_state(self, job):
        out = self._run(["scontrol", "show", "job", job], check=False).stdout
        for word in out.split():
            if word.startswith("JobState="):
                return word.split("=", 1)[1]
        return None

    def job_field(self, job, field):
        out = self._run(["scontrol", "show", "job", job], check=False).stdout
        for word in out.split():
            if word.startswith(field + "="):
                return word.split("=", 1)[1]
        return None

    def wait_state(self, job, states, timeout=120):
        deadline = time.time() + timeout
        state = None
        while time.time() < deadline:
            state = self.job_state(job)
            if state in states:
                return state
            time.sleep(0.5)
        raise RuntimeError(f"job {job} is {state}, not {states}, after {timeout} s:\n{self.logs()}")

    def scancel(self, args):
        self._run(["scancel"] + args)

    def logs(self, tail=30):
        out = []
        for name in ("slurmctld.log", "slurmd.log", "slurmctld.out", "slurmd.out", "munged.out"):
            p = os.path.join(self.root, "log", name)
            if os.path.exists(p):
                with open(p, errors="replace") as f:
                    lines = f.read().splitlines()[-tail:]
                out.append(f"--- {name}\n" + "\n".join(lines))
        return "\n".join(out)
