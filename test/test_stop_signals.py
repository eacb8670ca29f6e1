"""SIGINT and SIGTERM become one orderly stop request, never an exception (nodes/stop_signals.py).

Each case runs in a process of its own: the handlers belong to a process's main thread."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap

from helpers import checkout_env


def run(script: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(script)],
        env=checkout_env(),
        capture_output=True,
        text=True,
        timeout=30,
    )


def test_the_first_stop_signal_calls_back_once_and_no_interrupt_is_raised() -> None:
    done = run(
        """
        import os, signal, threading
        from octogripper_ros.nodes.stop_signals import StopSignals
        stopped, called = threading.Event(), []
        before = signal.getsignal(signal.SIGINT)  # SIG_IGN when started as a background job
        signals = StopSignals.install()
        assert StopSignals.install() is signals  # one per process
        signals.when_stopped(lambda name: (called.append(name), stopped.set()))
        os.kill(os.getpid(), signal.SIGINT)
        assert stopped.wait(10.0)
        os.kill(os.getpid(), signal.SIGTERM)  # a repeat: the stop is under way already
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):
            sum(range(100))  # Python-level handlers run here: none may raise
        signals.uninstall()
        restored = signal.getsignal(signal.SIGINT) is before
        print(called, signals.received, restored)
        """
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["['SIGINT']", "SIGINT", "True"]


def test_a_signal_before_anyone_listens_is_told_to_the_first_listener() -> None:
    done = run(
        """
        import os, signal, time
        from octogripper_ros.nodes.stop_signals import StopSignals
        signals = StopSignals.install()
        os.kill(os.getpid(), signal.SIGTERM)
        deadline = time.monotonic() + 5.0
        while signals.received is None and time.monotonic() < deadline:
            time.sleep(0.01)
        called = []
        signals.when_stopped(called.append)  # at once: the signal came already
        print(called)
        """
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "['SIGTERM']"


def test_a_hang_up_stops_too_unless_the_process_was_started_ignoring_it() -> None:
    # SIGINT and SIGTERM are taken even when ignored at the start (a background job ignores
    # SIGINT, yet launch stops its processes with it); see the last case below.
    script = """
        import os, signal, threading
        from octogripper_ros.nodes.stop_signals import StopSignals
        stopped = threading.Event()
        ignored = signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
        StopSignals.install().when_stopped(lambda name: stopped.set())
        if ignored:  # under nohup: still ignored, so the kernel drops it and the process lives on
            print(signal.getsignal(signal.SIGHUP) is signal.SIG_IGN)
        else:
            os.kill(os.getpid(), signal.SIGHUP)
            print(stopped.wait(10.0))
        """
    assert run(script).stdout.strip() == "True"
    ignored = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(script)],
        env=checkout_env(),
        capture_output=True,
        text=True,
        timeout=30,
        preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN),  # as nohup starts it
    )
    assert ignored.returncode == 0 and ignored.stdout.strip() == "True"


def test_sigint_stops_even_a_process_started_ignoring_it() -> None:
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            textwrap.dedent(
                """
                import os, signal, threading
                from octogripper_ros.nodes.stop_signals import StopSignals
                stopped = threading.Event()
                StopSignals.install().when_stopped(lambda name: stopped.set())
                os.kill(os.getpid(), signal.SIGINT)
                print(stopped.wait(10.0))
                """
            ),
        ],
        env=checkout_env(),
        capture_output=True,
        text=True,
        timeout=30,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),  # a background job
    )
    assert done.returncode == 0 and done.stdout.strip() == "True", done.stderr
