"""The audit of the seed paper: what the printed text gets wrong, and nothing else."""

import dataclasses

from harness.equations import paper

#: What a careful reader of the OCR text finds (checked by hand against the derivation):
#: each is (where-substring, matrix, row, col) for matrix entries or (where-substring,) for
#: equations. The audit must find exactly these.
EXPECTED = {
    ("section 5, closed-form solution", "K", 3, 4),
    ("section 5, closed-form solution", "K", 4, 2),
    ("section 5 C, q1 displaced by 1 (column 1 of S), force on m1", "S", 1, 1),
    ("section 5 A, equilibrium of the rear running gear", None, None, None),
    ("section 5 A, ordered equation set (2), row 2", None, None, None),
    ("section 5 A, ordered equation set (2), row 3", None, None, None),
    ("section 5 B, dissipation function D", None, None, None),
}


def test_audit_finds_exactly_the_misprints():
    found = {(f.where, f.matrix, f.row, f.col) for f in paper.audit()}
    assert found == EXPECTED


def test_ambiguous_readings_say_so():
    notes = {f.where: f.note for f in paper.audit()}
    assert notes["section 5 A, ordered equation set (2), row 3"].startswith("ambiguous")
    assert notes["section 5 B, dissipation function D"].startswith("ambiguous")
    assert notes["section 5, closed-form solution"] == ""


def test_a_correct_transcription_yields_no_finding(monkeypatch):
    fixed = tuple(dataclasses.replace(e, printed="k4*b2 - k3*b1")
                  if (e.matrix, e.row, e.col) == ("K", 3, 4) else e
                  for e in paper.PRINTED_MATRICES)
    monkeypatch.setattr(paper, "PRINTED_MATRICES", fixed)
    cells = {(f.matrix, f.row, f.col) for f in paper.audit()}
    assert ("K", 3, 4) not in cells and ("K", 4, 2) in cells


def test_json_form_has_the_keys():
    rows = [f.to_json() for f in paper.audit()]
    assert all({"where", "printed", "derived"} <= set(r) for r in rows)
    cell = next(r for r in rows if r.get("matrix") == "S")
    assert (cell["row"], cell["col"], cell["printed"], cell["derived"]) == (1, 1, "c1 + c2",
                                                                           "c1 + c3")
