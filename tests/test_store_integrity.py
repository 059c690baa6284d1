"""Damaged, truncated and foreign chunks never go into a result (docs/formats.md, "Checksums").

A damaged chunk is set aside and computed again, with a warning; a valid
chunk made with other settings is refused; stored results are checked when
they are loaded.
"""

import shutil
import warnings

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from slipadapt.experiments.search import run_search
from slipadapt.experiments.sweep import run_sweep
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT
from slipadapt.model.rules import all_rule_sets
from slipadapt.results.chunkstore import DamagedChunk, StoreMismatch
from slipadapt.results.search import load_search
from slipadapt.results.store import DamagedResult, read_table
from slipadapt.results.sweep import load_sweep

GRID = Grid(n_alpha=5, n_stiffness=4)
RULES = all_rule_sets()[::50]  # 16 rule sets


def arrays(result):
    return result.end, result.episodes, result.alpha, result.stiffness


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    out = tmp_path_factory.mktemp("clean")
    return out, run_sweep("angle", out, grid=GRID, rules=RULES, chunk_rules=4)


def copy_run(clean, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(clean[0], out)
    for name in ("rule_sets.parquet", "starts.parquet", "sweep.json"):
        (out / name).unlink()  # an unfinished sweep: only its chunks
    return out


def assert_same(result, clean):
    for x, y in zip(arrays(result), arrays(clean[1])):
        np.testing.assert_array_equal(x, y)


def rerun(out):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = run_sweep("angle", out, grid=GRID, rules=RULES, chunk_rules=4)
    return result, [w for w in caught if issubclass(w.category, DamagedChunk)]


def test_flipped_bytes_are_detected_and_the_chunk_recomputed(clean, tmp_path):
    out = copy_run(clean, tmp_path)
    path = out / "chunks" / "chunk-000001.parquet"
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid:mid + 16] = bytes(b ^ 0xFF for b in data[mid:mid + 16])
    path.write_bytes(bytes(data))
    result, caught = rerun(out)
    assert len(caught) == 1 and "chunk-000001" in str(caught[0].message)
    assert_same(result, clean)
    assert (out / "chunks" / "chunk-000001.parquet.damaged").read_bytes() == bytes(data)  # kept, not lost


def test_valid_parquet_with_half_the_rows_is_recomputed(clean, tmp_path):
    out = copy_run(clean, tmp_path)
    path = out / "chunks" / "chunk-000002.parquet"
    table = pq.read_table(path)
    pq.write_table(table.slice(0, table.num_rows // 2), path)  # keeps the schema metadata
    result, caught = rerun(out)
    assert len(caught) == 1 and "checksum" in str(caught[0].message)
    assert_same(result, clean)


def test_rewritten_chunk_without_integrity_record_is_recomputed(clean, tmp_path):
    out = copy_run(clean, tmp_path)
    path = out / "chunks" / "chunk-000000.parquet"
    cols, _ = read_table(path)
    cols["alpha"] = cols["alpha"] + 1.0
    pq.write_table(pa.table(cols), path)
    result, caught = rerun(out)
    assert len(caught) == 1 and "integrity record" in str(caught[0].message)
    assert_same(result, clean)


def test_chunk_moved_to_another_index_is_recomputed(clean, tmp_path):
    out = copy_run(clean, tmp_path)
    chunks = out / "chunks"
    shutil.copy(chunks / "chunk-000000.parquet", chunks / "chunk-000003.parquet")
    result, caught = rerun(out)
    assert len(caught) == 1 and "chunk-000003" in str(caught[0].message)
    assert_same(result, clean)


def test_chunk_copied_from_a_run_with_other_settings_is_refused(clean, tmp_path):
    other = tmp_path / "other"
    run_sweep("angle", other, interpretation=DEFAULT.replace(max_episodes=50), grid=GRID, rules=RULES,
              chunk_rules=4)
    out = copy_run(clean, tmp_path)
    shutil.copy(other / "chunks" / "chunk-000001.parquet", out / "chunks" / "chunk-000001.parquet")
    before = {p.name: p.read_bytes() for p in (out / "chunks").iterdir()}
    with pytest.raises(StoreMismatch, match="chunk-000001.*different settings"):
        run_sweep("angle", out, grid=GRID, rules=RULES, chunk_rules=4)
    assert {p.name: p.read_bytes() for p in (out / "chunks").iterdir()} == before  # nothing changed


def test_deleted_manifest_and_other_settings_are_refused(clean, tmp_path):
    out = copy_run(clean, tmp_path)
    (out / "chunks" / "manifest.json").unlink()
    with pytest.raises(StoreMismatch, match="different settings"):
        run_sweep("angle", out, interpretation=DEFAULT.replace(max_episodes=50), grid=GRID, rules=RULES,
                  chunk_rules=4)
    assert not (out / "chunks" / "manifest.json").exists()


def test_deleted_manifest_and_same_settings_reuse_the_chunks(clean, tmp_path):
    out = copy_run(clean, tmp_path)
    (out / "chunks" / "manifest.json").unlink()
    result, caught = rerun(out)
    assert not caught and (out / "chunks" / "manifest.json").exists()
    assert_same(result, clean)


def test_damaged_search_chunk_is_recomputed_and_foreign_one_refused(tmp_path):
    kw = dict(grid=Grid(n_alpha=3, n_stiffness=3), sample=60, chunk_pairs=20)
    clean = run_search(tmp_path / "clean", **kw)
    out = tmp_path / "run"
    shutil.copytree(tmp_path / "clean" / "chunks", out / "chunks")
    path = out / "chunks" / "chunk-000001.parquet"
    table = pq.read_table(path)
    pq.write_table(table.slice(0, 10), path)
    with pytest.warns(DamagedChunk):
        again = run_search(out, **kw)
    np.testing.assert_array_equal(again.successes, clean.successes)
    other = run_search(tmp_path / "other", seed=1, **kw)
    assert not np.array_equal(other.pair, clean.pair)
    shutil.copy(tmp_path / "other" / "chunks" / "chunk-000002.parquet", out / "chunks" / "chunk-000002.parquet")
    (out / "search.json").unlink()
    with pytest.raises(StoreMismatch):
        run_search(out, **kw)


def test_loading_checks_rows_and_types(clean, tmp_path):
    out = tmp_path / "sweep"
    shutil.copytree(clean[0], out)
    assert_same(load_sweep(out), clean)
    table = pq.read_table(out / "starts.parquet")
    pq.write_table(table.slice(0, table.num_rows - 3), out / "starts.parquet")
    with pytest.raises(DamagedResult, match="starts.parquet"):
        load_sweep(out)
    (out / "starts.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(DamagedResult, match="starts.parquet"):
        load_sweep(out)
    (out / "starts.parquet").unlink()
    with pytest.raises(DamagedResult, match="missing"):
        load_sweep(out)


def test_load_search_checks_its_tables(tmp_path):
    run_search(tmp_path, grid=Grid(n_alpha=2, n_stiffness=2), sample=30, chunk_pairs=10)
    assert load_search(tmp_path).pair.size == 30
    table = pq.read_table(tmp_path / "top_starts.parquet")
    pq.write_table(table.slice(1), tmp_path / "top_starts.parquet")
    with pytest.raises(DamagedResult, match="top_starts"):
        load_search(tmp_path)


def test_table_from_before_checksums_loads_with_a_warning(clean, tmp_path):
    """A finished result of an older slipadapt (provenance, no integrity record) stays readable, with a warning."""
    from slipadapt.results.store import INTEGRITY_KEY

    out = tmp_path / "old"
    shutil.copytree(clean[0], out)
    for name in ("rule_sets.parquet", "starts.parquet"):
        table = pq.read_table(out / name)
        meta = {k: v for k, v in table.schema.metadata.items() if k != INTEGRITY_KEY}
        pq.write_table(table.replace_schema_metadata(meta), out / name)
    with pytest.warns(UserWarning, match="before tables carried checksums"):
        assert_same(load_sweep(out), clean)


def test_store_of_an_older_format_is_refused_with_a_reason(clean, tmp_path):
    import json

    out = copy_run(clean, tmp_path)
    manifest = out / "chunks" / "manifest.json"
    manifest.write_text(json.dumps(dict(json.loads(manifest.read_text()), format=1)))
    with pytest.raises(StoreMismatch, match="older slipadapt"):
        run_sweep("angle", out, grid=GRID, rules=RULES, chunk_rules=4)
