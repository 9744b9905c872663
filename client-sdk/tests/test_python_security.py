"""Tokens from Python (issue 43): the `token=` and `token_file=` keywords of `Jobs.connect` and
`Participant.connect`, a missing or wrong token refused as Unauthenticated, another tenant's job
answered NotFound."""

from __future__ import annotations

import subprocess

import pytest

import surfzone
from conftest import Server, surfzone_bin


def new_token(name: str) -> tuple[str, str]:
    out = subprocess.run([surfzone_bin(), "token", "new", name], check=True, capture_output=True, text=True)
    token, line = out.stdout.splitlines()
    return token, line


@pytest.fixture
def tenants(tmp_path):
    lab, l1 = new_token("lab")
    other, l2 = new_token("other")
    tokens = tmp_path / "tokens.txt"
    tokens.write_text(f"{l1}\n{l2}\n")
    s = Server(tmp_path / "data", ["--tokens", str(tokens)])
    yield s, lab, other, tmp_path
    s.stop()


def test_tokens_from_keywords_and_files(tenants, repo):
    server, lab, other, tmp = tenants
    with pytest.raises(surfzone.RefusedError) as e:
        surfzone.Jobs.connect(server.url, 30.0).list()
    assert e.value.code == "Unauthenticated"
    with pytest.raises(surfzone.RefusedError) as e:
        surfzone.Jobs.connect(server.url, 30.0, token="szt_wrong").list()
    assert e.value.code == "Unauthenticated"
    jobs = surfzone.Jobs.connect(server.url, 60.0, token=lab)
    scene = (repo / "examples" / "scenes" / "dambreak2d.xml").read_text()
    job = jobs.submit(scene, scene_name="dambreak2d.xml", tmax=0.01, tout=0.01)
    assert jobs.watch(job).state == "completed"
    f = tmp / "other.token"
    f.write_text(f"# the other lab's\n{other}\n")
    theirs = surfzone.Jobs.connect(server.url, 30.0, token_file=str(f))
    assert job not in [j.id for j in theirs.list()]
    with pytest.raises(surfzone.RefusedError) as e:
        theirs.status(job)
    assert e.value.code == "NotFound"
    p = surfzone.Participant.connect(server.url, 30.0, token=lab)
    opened = p.open_session((repo / "examples" / "scenes" / "coupled_box.xml").read_text(), name="tokens")
    assert opened.session
