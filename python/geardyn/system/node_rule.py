"""The name of a beam shaft's node, `SHAFT.nodeK`: the rule every key that names a node checks."""

from __future__ import annotations

import re
from typing import Any

from .. import _rules as R


class NodeRule:
    """A node of a beam shaft: `SHAFT.nodeK` (the shaft's name, `.node`, the node index)."""

    kind = "node"
    allowed = "a beam shaft's node SHAFT.nodeK (K from 0 to the number of its elements)"
    pattern = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\.node([0-9]+)\Z")

    def check(self, name: str, v: Any, unit: str | None = None, what: str = "key") -> str:
        if isinstance(v, str) and len(v) <= 80 and self.pattern.match(v):
            return v
        raise R.ParameterError(f"invalid {what} '{name}' = {R.show(v)}: allowed {self.allowed}")
