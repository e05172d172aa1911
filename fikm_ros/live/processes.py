"""Start the executables as real processes on a private DDS domain and stop them cleanly."""
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import tempfile

from fikm_ros.errors import ConfigError
from fikm_ros.paths import share_dir

#: Fast DDS's profile of fikm's launchers: a participant heard in 0.2 s, not up to 3 (its file).
PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'
#: What a process that joins a private domain takes into its own environment.
DOMAIN_VARIABLES = ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', PROFILE_VARIABLE)


def executable(name: str) -> str:
    """Return the path of one of the package's executables (the venv's, or on PATH)."""
    here = Path(sys.executable).parent / name
    found = str(here) if here.exists() else shutil.which(name)
    if found is None:
        raise ConfigError(f'cannot find the executable {name!r}: run make setup')
    return found


def private_env(domain_id: int) -> dict[str, str]:
    """Return the environment with its own ROS_DOMAIN_ID, discovery on this host only.

    With Fast DDS's profile of config/fastdds_discovery.xml where none is set.
    """
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    profile = share_dir() / 'config' / 'fastdds_discovery.xml'
    if profile.is_file():  # a user's own profile stays
        env.setdefault(PROFILE_VARIABLE, str(profile))
    return env


def join_domain(domain_id: int) -> dict[str, str]:
    """Put this process on the private domain (before its rclpy.init); return private_env.

    Fast DDS reads its profile once, at a process's first participant: the first call wins.
    """
    env = private_env(domain_id)
    os.environ.update({k: env[k] for k in DOMAIN_VARIABLES if k in env})
    return env


class Processes:
    """A group of processes sharing one environment; a context manager that stops them all."""

    def __init__(self, env: dict[str, str], log_dir: Path | None = None) -> None:
        """Logs go to log_dir (a temporary folder by default), one file per process."""
        self.env = env
        self.log_dir = log_dir or Path(tempfile.mkdtemp(prefix='fikm_'))
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, name: str, args: list[str]) -> subprocess.Popen:
        """Start executable ``args[0]`` (a package executable name) as process name."""
        log = open(self.log_dir / f'{name}.log', 'wb')  # noqa: SIM115 - closed with the process
        proc = subprocess.Popen([executable(args[0]), *args[1:]], env=self.env, stdout=log,
                                stderr=subprocess.STDOUT)
        self.procs[name] = proc
        return proc

    def log(self, name: str) -> str:
        """Return what process name printed so far."""
        return (self.log_dir / f'{name}.log').read_text(errors='replace')

    def alive(self) -> str:
        """Return each process's state in one line: 'fikm_node running, sim_arm_node exited 1'."""
        return ', '.join(f'{name} ' + ('running' if proc.poll() is None
                                       else f'exited {proc.returncode}')
                         for name, proc in self.procs.items())

    def stop(self, name: str, sig: int = signal.SIGINT, timeout: float = 10.0) -> int:
        """Send sig to process name and wait; kill it if it does not end; return its code."""
        proc = self.procs[name]
        if proc.poll() is None:
            proc.send_signal(sig)
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        return int(proc.returncode)

    def stop_all(self) -> dict[str, int]:
        """Stop every process (newest first) with SIGINT; return their exit codes."""
        return {name: self.stop(name) for name in reversed(list(self.procs))}

    def __enter__(self) -> 'Processes':
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_all()
