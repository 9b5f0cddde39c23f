"""Background work (app.lab.background): answers come from a child process, the newest
request wins, a request made while one computes waits (older waiting ones are dropped),
errors and a dead child are answered, and the caller never blocks."""

from __future__ import annotations

import os
import time

import pytest

from app.lab.background import BackgroundError, BackgroundJob


def answered(job: BackgroundJob):
    assert job.wait(60.0)
    out = job.poll()
    assert out is not None and not job.busy
    return out


def test_the_answer_is_computed_in_another_process():
    job = BackgroundJob()
    job.submit(os.getpid)
    out = answered(job)
    assert out.error is None and out.value != os.getpid() and out.seconds >= 0.0
    assert job.poll() is None                            # handed over once


def test_requests_made_while_one_computes_are_coalesced_to_the_newest(tmp_path):
    job = BackgroundJob()
    job.submit(time.sleep, 0.5)
    tickets = [job.submit(os.mkdir, tmp_path / f"d{k}") for k in range(4)]
    assert job.busy and job.poll() is None               # the caller did not wait
    out = answered(job)
    assert out.ticket == tickets[-1] == 5
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d3"]  # d0..d2 never ran


def test_an_error_is_answered_and_the_next_request_still_works():
    job = BackgroundJob()
    job.submit(int, "not a number")
    out = answered(job)
    assert isinstance(out.error, ValueError) and out.value is None
    job.submit(lambda: 1)                                # not picklable: refused, answered
    assert answered(job).error is not None
    job.submit(divmod, 7, 3)
    assert answered(job).value == (2, 1)


def test_a_dead_child_is_answered_and_replaced():
    job = BackgroundJob()
    job.submit(os._exit, 3)
    assert isinstance(answered(job).error, BackgroundError)
    job.submit(sum, [1, 2, 3])
    assert answered(job).value == 6


def test_a_closed_job_drops_its_answer_and_takes_no_more():
    job = BackgroundJob()
    job.submit(time.sleep, 0.2)
    job.close()
    assert not job.busy and job.wait(0.0) and job.poll() is None
    with pytest.raises(RuntimeError, match="closed"):
        job.submit(sum, [1])
