"""The jobs client from Python: submit, watch, list, status, fetch, cancel, and refusals."""

from __future__ import annotations

import pytest

import surfzone


def test_a_job_is_submitted_watched_and_fetched(server, repo, tmp_path):
    jobs = surfzone.Jobs.connect(server.url, 60.0)
    scene = (repo / "examples" / "scenes" / "dambreak2d.xml").read_text()
    job = jobs.submit(scene, scene_name="dambreak2d.xml", tmax=0.02, tout=0.01)
    seen = []
    last = jobs.watch(job, seen.append)
    assert last.state == "completed", last.error
    assert last.is_terminal and last.steps > 0 and last.time_s >= 0.02 - 1e-9
    assert seen and all(isinstance(j, surfzone.Job) for j in seen)
    assert jobs.status(job).state == "completed"
    assert job in [j.id for j in jobs.list()]
    files, size = jobs.fetch(job, str(tmp_path / "out"))
    assert files > 0 and size > 0
    assert any(p.suffix == ".vtu" for p in (tmp_path / "out").rglob("*"))


def test_a_bad_scene_and_an_unknown_job_are_refused_with_the_servers_message(server):
    jobs = surfzone.Jobs.connect(server.url, 30.0)
    with pytest.raises(surfzone.RefusedError) as e:
        jobs.submit("<case><casedef>", scene_name="broken.xml")
    assert e.value.code == "InvalidArgument"
    assert "broken.xml" in e.value.message
    with pytest.raises(surfzone.RefusedError) as e:
        jobs.status("no-such-job")
    assert e.value.code == "NotFound"


def test_an_exception_in_the_watch_callback_is_raised_after_the_watch(server, repo):
    jobs = surfzone.Jobs.connect(server.url, 60.0)
    scene = (repo / "examples" / "scenes" / "dambreak2d.xml").read_text()
    job = jobs.submit(scene, scene_name="dambreak2d.xml", tmax=0.01, tout=0.01)

    def boom(_):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        jobs.watch(job, boom)
    assert jobs.watch(job).is_terminal
