"""torchrun (torch.distributed.run) with the one fix torch 1.13 needs on Python 3.11; same arguments.

    python -m drum_learning.torchrun --nproc_per_node 2 -m drum_learning.train --bags DIR ...

Python 3.11 no longer lists an IntFlag's zero member (or aliases) when iterating the class, so torch 1.13's
`Std.from_str("0")` returns None and every launch with the default `--redirects 0 --tee 0` dies in `to_map`
('NoneType' object has no attribute 'get'). Plain torch.distributed.run works when given `--redirects 1 --tee 1`.
"""

from __future__ import annotations

import re
import sys

from torch.distributed.elastic.multiprocessing import api

_VALUE = re.compile(r"^[0123]$")
_MAPPING = re.compile(r"^(\d:[0123],)*(\d:[0123])$")


def std_from_str(vm: str) -> api.Std | dict[int, api.Std]:
    """'0'..'3' -> Std; '0:3,1:0' -> {local rank: Std} (torch's semantics, by value instead of by iteration)."""
    if _VALUE.match(vm):
        return api.Std(int(vm))
    if _MAPPING.match(vm):
        return {int(i): api.Std(int(v)) for i, v in (m.split(":") for m in vm.split(","))}
    raise ValueError(f"{vm} does not match: <{_VALUE.pattern}> or <{_MAPPING.pattern}>")


def patch() -> None:
    api.Std.from_str = staticmethod(std_from_str)  # type: ignore[assignment]


def main() -> int:
    patch()
    from torch.distributed.run import main as run_main

    run_main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
