"""docs/architecture.md lists the gear train's element kinds in the order the loops visit them:
the `kinds!` list of crates/geardyn-core/src/train/elements/mod.rs, every kind named, none missing."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _kinds() -> list[str]:
    src = (ROOT / "crates/geardyn-core/src/train/elements/mod.rs").read_text()
    block = re.search(r"^kinds! \{\n(.*?)^\}", src, re.S | re.M)
    assert block, "no kinds! list in elements/mod.rs"
    return re.findall(r"^\s+(\w+): \w+,", block.group(1), re.M)


def _listed(kinds: list[str], text: str) -> list[int]:
    return [text.find(f"`{k}`") for k in kinds]


def test_the_architecture_page_lists_every_element_kind_in_visiting_order():
    kinds = _kinds()
    assert "spatial" in kinds and kinds.index("spatial") == kinds.index("bodies") + 1, kinds
    doc = (ROOT / "docs/architecture.md").read_text()
    start = doc.index("The element kinds today, in visiting order:")
    text = doc[start:doc.index("\n\n", start)]
    at = _listed(kinds, text)
    assert all(p >= 0 for p in at), [k for k, p in zip(kinds, at) if p < 0]
    assert at == sorted(at), [k for k, _ in sorted(zip(kinds, at), key=lambda kp: kp[1])]


def test_the_check_finds_a_kind_missing_or_out_of_order():
    kinds = ["bodies", "spatial", "stages"]
    assert _listed(kinds, "`bodies`, `stages`")[1] == -1
    at = _listed(kinds, "`bodies`, `stages`, `spatial`")
    assert at != sorted(at)
