"""docs/requirements-sea-lopes.md cannot rot: every spec ID has one row, every test id and code path exists."""
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
DOC = ROOT / 'docs' / 'requirements-sea-lopes.md'
IDS = ([f'SEA-P{i}' for i in range(1, 5)] + [f'SEA-C{i}' for i in range(1, 7)]
       + [f'SEA-A{i}' for i in range(1, 8)] + [f'SEA-T{i}' for i in range(1, 10)]
       + [f'LOPES-{i}' for i in range(1, 7)])
STATUSES = {'met+tested', 'met, untested', 'partly', 'not met'}
TEST_ID = re.compile(r'`(src/[\w/.-]+\.py)::(test_\w+)`')
CODE_REF = re.compile(r'`(rehab_\w+)/([\w/]+\.(?:py|urdf))(?::(\w+))?')


def _rows() -> dict:
    rows = {}
    for line in DOC.read_text(encoding='utf-8').splitlines():
        body = line.strip()[1:-1] if line.startswith('| ') else ''
        cells = [c.strip() for c in re.split(r'(?<!\\)\|', body)] if body else []   # '\|' is a literal bar
        if cells and re.fullmatch(r'(SEA-[PCAT]\d|LOPES-\d)', cells[0]):
            assert cells[0] not in rows, f'{cells[0]}: two rows'
            assert len(cells) == 6, f'{cells[0]}: expected 6 cells, got {len(cells)}'
            rows[cells[0]] = cells
    return rows


def test_all_32_ids_have_exactly_one_row_with_a_known_status():
    rows = _rows()
    assert len(IDS) == 32   # 4 + 6 + 7 + 9 + 6, spec §5
    assert sorted(rows) == sorted(IDS), set(IDS) ^ set(rows)
    for rid, cells in rows.items():
        assert cells[2] in STATUSES, f'{rid}: status {cells[2]!r} not in {STATUSES}'


def test_status_counts_in_the_text_match_the_table():
    rows = _rows()
    text = DOC.read_text(encoding='utf-8')
    counts = {s: sum(c[2] == s for c in rows.values()) for s in ('met+tested', 'partly', 'not met')}
    expected = (f"Status counts: {counts['met+tested']} met+tested, {counts['partly']} partly, "
                f"{counts['not met']} not met")
    assert expected in text


@pytest.mark.parametrize('rid', IDS)
def test_every_named_test_exists(rid):
    cells = _rows()[rid]
    ids = TEST_ID.findall(cells[4])
    if cells[2] in ('met+tested', 'partly'):
        assert ids, f'{rid}: status {cells[2]!r} but no test named'
    assert len(ids) == len(re.findall('::', cells[4])), f'{rid}: a test id is not in `src/...py::test_x` form'
    for path, name in ids:
        file = ROOT / path
        assert file.is_file(), f'{rid}: {path} does not exist'
        assert re.search(rf'^def {name}\(', file.read_text(encoding='utf-8'), re.M), \
            f'{rid}: {path} has no def {name}('


@pytest.mark.parametrize('rid', IDS)
def test_every_named_code_path_exists(rid):
    refs = CODE_REF.findall(_rows()[rid][3])
    assert refs, f'{rid}: no code reference'
    for pkg, rest, symbol in refs:
        file = next((f for f in (ROOT / 'src' / pkg / pkg / rest, ROOT / 'src' / pkg / rest) if f.is_file()), None)
        assert file is not None, f'{rid}: {pkg}/{rest} not found under src/{pkg}'
        if symbol:
            assert re.search(rf'^\s*(def|class) {symbol}\b|^{symbol}\b.*=', file.read_text(encoding='utf-8'),
                             re.M), f'{rid}: {pkg}/{rest} has no {symbol}'
