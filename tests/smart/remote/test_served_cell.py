"""A cell served on its own (`smart serve`) and a task run against it (`smart run --remote`), as
two processes over Zenoh on loopback: in lockstep the same run as a local one, to the last digit;
refusals that name what is wrong; and what each side does when the other dies."""

from __future__ import annotations

import json
import shutil
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
from processes import ENV, ROOT, free_port, smart, stop

EXAMPLES = ROOT / "examples"


@contextmanager
def serving(cell: str, *args: str):
    """``smart serve CELL`` on a fresh loopback port: yields (endpoint, process)."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    p = subprocess.Popen(
        smart("serve", cell, "--listen", endpoint, *args),
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert p.stdout is not None
        first = p.stdout.readline()  # "serving cell ... on ...": it listens
        assert "serving cell" in first, first + (p.stderr.read() if p.poll() is not None else "")
        yield endpoint, p
    finally:
        if p.poll() is None:
            p.terminate()
        stop(p)


def run_remote(task: str, endpoint: str, *args: str, timeout_s: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        smart("run", str(EXAMPLES / task), "--remote", endpoint, *args),
        env=ENV,
        capture_output=True,
        text=True,
        timeout=timeout_s,
    )


def wait_for(p: subprocess.Popen, text: str, timeout_s: float) -> str:
    """Lines of ``p``'s stdout up to one that holds ``text``."""
    assert p.stdout is not None
    end, seen = time.monotonic() + timeout_s, []
    while time.monotonic() < end:
        line = p.stdout.readline()
        if not line:
            break
        seen.append(line)
        if text in line:
            return "".join(seen)
    raise AssertionError(f"no line with {text!r} within {timeout_s} s: {''.join(seen)}")


def _local(task: str, out) -> None:
    subprocess.run(
        smart("run", str(EXAMPLES / task), "--json", str(out)),
        env=ENV, capture_output=True, text=True, timeout=300, check=True,
    )  # fmt: skip


@pytest.mark.parametrize("task", ["beam_carry.task", "triple_lift.task"])
def test_a_lockstep_remote_run_gives_the_local_summary_to_the_last_digit(task, tmp_path):
    with serving("sandia", "--lockstep", "--tasks", "1") as (endpoint, server):
        remote = run_remote(task, endpoint, "--json", str(tmp_path / "remote.json"))
        assert remote.returncode == 0, remote.stderr
        out, _ = stop(server)
    _local(task, tmp_path / "local.json")
    assert (tmp_path / "remote.json").read_text() == (tmp_path / "local.json").read_text()
    assert json.loads((tmp_path / "remote.json").read_text())["outcome"] == "success"
    assert "ended at" in out


def test_a_second_task_is_refused_while_one_is_served():
    from smart.cells import cell_named
    from smart.remote import RemoteCell

    with serving("sandia", "--lockstep") as (endpoint, _server):
        first = RemoteCell(cell_named("sandia").with_robots(["puma_a", "puma_b"]), endpoint, task="first")
        try:
            second = run_remote("beam_carry.task", endpoint)
        finally:
            first.close()
    assert second.returncode == 2
    assert "refused the task: the cell is serving task 'first': one task at a time" in second.stderr
    assert "Traceback" not in second.stderr


def test_a_cell_other_than_the_tasks_is_refused_by_name():
    with serving("sandia_par4", "--lockstep") as (endpoint, _server):
        r = run_remote("beam_carry.task", endpoint)
    assert r.returncode == 2
    assert "this is cell 'sandia_par4', the task asks for cell 'sandia'" in r.stderr


def test_an_address_beyond_loopback_needs_tls_or_insecure():
    r = subprocess.run(
        smart("serve", "sandia", "--listen", "tcp/0.0.0.0:7447"), env=ENV, capture_output=True, text=True,
        timeout=60,
    )  # fmt: skip
    assert r.returncode == 2
    assert "reachable beyond this machine: use tls/0.0.0.0:PORT with certificates, or --insecure" in r.stderr


def test_what_a_remote_run_cannot_do_is_refused_before_it_connects():
    r = run_remote("beam_carry.task", "tcp/127.0.0.1:9", "--fault", "stall:puma_a.j2@3")
    assert r.returncode == 2
    assert "--fault with --remote: not available in a run against a served cell" in r.stderr


@pytest.mark.alone  # a detection time and a rest, on the wall clock (tests/conftest.py)
def test_the_cell_dies_the_task_ends_in_its_failure_state(tmp_path):
    with serving("sandia") as (endpoint, server):
        task = subprocess.Popen(
            smart("run", str(EXAMPLES / "beam_carry.task"), "--remote", endpoint, "--json", str(tmp_path / "s.json")),
            env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        wait_for(server, "serving task", 30)

        time.sleep(4.0)  # the beam held, on its way up
        server.kill()
        _out, err = stop(task, 60)
    assert task.returncode == 3, err
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["outcome"] == "failure"
    fault = next(line for line in summary["log"] if "no state from the served cell" in line)
    detected_ms = float(fault.split("for ")[1].split(" ms")[0])
    assert 100 <= detected_ms <= 150, fault
    assert "Traceback" not in err


@pytest.mark.alone
def test_the_task_dies_its_robots_come_to_rest_and_hold():
    with serving("sandia", "--tasks", "1") as (endpoint, server):
        task = subprocess.Popen(
            smart("run", str(EXAMPLES / "beam_carry.task"), "--remote", endpoint),
            env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        wait_for(server, "serving task", 30)

        time.sleep(4.5)  # lifting
        task.kill()
        stop(task)
        said = wait_for(server, "ended at", 60)
    assert "no wave over the wire for 101 ticks (budget 100 ms)" in said
    assert "each robot brings its motion to rest along its path and holds" in said
    rest = next(line for line in said.splitlines() if "its robots" in line)
    assert "at rest" in rest and "not at rest" not in rest, rest


def _certificates(d: Path) -> None:
    """A certificate authority, and a certificate it signed for each side (for localhost)."""
    ext = "subjectAltName=DNS:localhost,IP:127.0.0.1\nbasicConstraints=CA:FALSE\n"
    ext += "keyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=serverAuth,clientAuth\n"

    def ssl(*args: str) -> None:
        subprocess.run(["openssl", *args], cwd=d, check=True, capture_output=True, timeout=60)

    ssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key", "-out", "ca.pem",
        "-days", "1", "-subj", "/CN=smart-test-ca")  # fmt: skip
    for who in ("cell", "task"):
        (d / f"{who}.ext").write_text(ext)
        ssl("req", "-newkey", "rsa:2048", "-nodes", "-keyout", f"{who}.key", "-out", f"{who}.csr",
            "-subj", "/CN=localhost")  # fmt: skip
        ssl("x509", "-req", "-in", f"{who}.csr", "-CA", "ca.pem", "-CAkey", "ca.key", "-CAcreateserial",
            "-out", f"{who}.pem", "-days", "1", "-extfile", f"{who}.ext")  # fmt: skip


@pytest.mark.skipif(shutil.which("openssl") is None, reason="makes its certificates with openssl")
def test_over_mutual_tls_a_task_with_a_signed_certificate_runs_one_without_is_not(tmp_path):
    _certificates(tmp_path)
    endpoint = f"tls/localhost:{free_port()}"
    cell = ("--tls-ca", str(tmp_path / "ca.pem"), "--tls-cert", str(tmp_path / "cell.pem"),
            "--tls-key", str(tmp_path / "cell.key"))  # fmt: skip
    server = subprocess.Popen(
        smart("serve", "sandia", "--listen", endpoint, "--lockstep", *cell),
        env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        wait_for(server, "serving cell", 30)
        stranger = run_remote("beam_carry.task", endpoint, "--tls-ca", str(tmp_path / "ca.pem"))
        signed = run_remote(
            "beam_carry.task", endpoint, "--tls-ca", str(tmp_path / "ca.pem"),
            "--tls-cert", str(tmp_path / "task.pem"), "--tls-key", str(tmp_path / "task.key"),
        )  # fmt: skip
    finally:
        server.terminate()
        stop(server)
    assert stranger.returncode == 2
    assert "no cell answered" in stranger.stderr or "cannot connect" in stranger.stderr, stranger.stderr
    assert signed.returncode == 0, signed.stderr
    assert "result: success" in signed.stdout


def test_a_tls_endpoint_without_its_certificates_is_refused_with_what_is_missing():
    r = subprocess.run(smart("serve", "sandia", "--listen", "tls/localhost:7447"), env=ENV,
                       capture_output=True, text=True, timeout=60)  # fmt: skip
    assert r.returncode == 2
    assert "listening on tls/... needs this side's --tls-cert and --tls-key" in r.stderr
