"""Built models kept on disk (``injnet.solver.built``): a warm process loads the model it built
before, and runs it to the same bits as one built anew, for any values of its late-bound
parameters; a damaged file is built again; another structure is another model."""

from __future__ import annotations

import logging

import pytest

import injnet
from injnet.solver import built, cache
from tests.conftest import circuit
from tests.solver.test_codegen import ACTUATOR, same


@pytest.fixture
def kept(tmp_path, monkeypatch):
    """A run configuration on a folder of its own, every build kept (however fast)."""
    monkeypatch.setattr(built, "KEEP_AFTER", 0.0)
    return injnet.RunConfig(machine_code=False, cache=tmp_path)


def _run(config: injnet.RunConfig, **values) -> injnet.Results:
    c = circuit(ACTUATOR)
    if values:
        c = c.with_overrides(values)
    return injnet.compile(c, config=config).simulate(t_end=1e-3, dt=1e-5)


def test_a_warm_process_loads_the_model_and_gets_the_same_bits(kept, monkeypatch):
    cold = _run(kept)
    assert len(cache.entries(kept.cache, cache.MODEL_SUFFIX)) == 1

    def no_build(circuit):
        raise AssertionError("the kept model was built again")

    monkeypatch.setattr("injnet.compiler.dae.compile_circuit", no_build)
    warm = _run(kept)
    assert same(cold, warm)
    # other numbers for the same structure: the loaded model takes them
    stiffer = _run(kept, **{"spring.k": "150 kN/m", "cv.volume": "80 mm^3"})
    monkeypatch.undo()
    built_anew = _run(injnet.RunConfig(machine_code=False, cache=kept.cache / "other"),
                      **{"spring.k": "150 kN/m", "cv.volume": "80 mm^3"})
    assert same(stiffer, built_anew)
    assert not same(stiffer, cold)


def test_a_damaged_model_file_is_built_again_and_said(kept, caplog):
    cold = _run(kept)
    (path,) = cache.entries(kept.cache, cache.MODEL_SUFFIX)
    path.write_bytes(b"not a model")  # what a stray write, or another user, could put there
    with caplog.at_level(logging.WARNING, logger="injnet"):
        again = _run(kept)
    assert same(cold, again)
    assert "is not verified (damaged: its contents do not match the digest" in caplog.text
    assert cache.verified(kept.cache, path.name[: -len(cache.MODEL_SUFFIX)],
                          cache.MODEL_SUFFIX) == path  # kept again, with a new digest


def test_a_model_file_others_can_write_is_never_unpickled(kept, caplog, monkeypatch):
    """Unpickling runs code: a kept model that another user could have written is not read,
    even when its digest matches (whoever wrote the file could write the digest too)."""
    _run(kept)
    (path,) = cache.entries(kept.cache, cache.MODEL_SUFFIX)
    path.chmod(0o666)

    def no_read(*args, **kwargs):
        raise AssertionError("an unverified model file was unpickled")

    monkeypatch.setattr(built.pickle, "load", no_read)
    with caplog.at_level(logging.WARNING, logger="injnet"):
        _run(kept)
    assert "is not verified (writable by others" in caplog.text


def test_another_structure_is_another_model_and_clear_removes_them(kept):
    _run(kept)
    finer = ACTUATOR.replace("cv:     {type: chamber, volume: 100 mm^3, p0: 1 bar}",
                             "cv:     {type: chamber, volume: 100 mm^3, p0: 1 bar}\n"
                             "  leak:   {type: orifice, d: 0.01 mm, cd: 0.6}")
    assert built.key(circuit(ACTUATOR)) != built.key(circuit(finer))
    assert built.key(circuit(ACTUATOR)) == built.key(
        circuit(ACTUATOR).with_overrides({"spring.k": "1 MN/m"}))
    count, size = cache.clear(kept.cache)
    assert count == 0 and size > 0  # no library (the VM runs), the model's bytes
    assert not cache.entries(kept.cache, cache.MODEL_SUFFIX)
