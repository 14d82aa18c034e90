"""The short form ``tasp batch PROBLEM... --seeds 1-20``: the same spec, from options.

Why build a ``BatchSpec``: one expansion, one key, one validation for both forms; an
option given a bad value is refused with the option's name, as the spec would be at
its key.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import ValidationError

from tasp_cli.batch.spec import BatchSpec, LoadedSpec, is_spec, load_spec
from tasp_cli.errors import UserError

#: Options of the short form, by the spec key each one sets.
SHORT_OPTIONS = {"seeds": "--seeds", "time_limit": "--time-limit", "perturb": "--perturb",
                 "record": "--record", "timeout": "--timeout", "memory_mib": "--memory"}


def short_spec(problems: list[Path], options: dict[str, Any]) -> BatchSpec:
    """A spec over ``problems`` (relative to the working directory) from CLI options."""
    data: dict[str, Any] = {"tasp": 1, "problems": [str(p) for p in problems]}
    if options.get("seeds") is not None:
        data["seeds"] = options["seeds"]
    if options.get("time_limit") is not None:
        data["plan"] = {"time_limit": options["time_limit"]}
    if options.get("perturb") or options.get("record"):
        data["simulate"] = {"perturb": options.get("perturb") or None,
                            "record": options.get("record") or None}
    limits = {k: options[k] for k in ("timeout", "memory_mib") if options.get(k) is not None}
    if limits:
        data["limits"] = limits
    try:
        return BatchSpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = [str(p) for p in err["loc"]]
        key = next((k for k in reversed(loc) if k in SHORT_OPTIONS), loc[0] if loc else "")
        raise UserError(f"invalid {SHORT_OPTIONS.get(key, key)}: {err['msg']}") from None


def resolve(inputs: list[Path], options: dict[str, Any]) -> tuple[BatchSpec, Path,
                                                                   LoadedSpec | None]:
    """(spec, the folder its paths are relative to, the loaded spec file or None).

    One file that is a spec is the long form; anything else is a list of problems.
    Options that belong in a spec are refused beside one, so that a spec file alone
    says what a run directory holds.
    """
    if len(inputs) == 1 and is_spec(inputs[0]):
        given = [SHORT_OPTIONS[k] for k, v in options.items()
                 if v not in (None, False, [], ())]
        if given:
            raise UserError(f"{', '.join(given)} set what the spec file says: write "
                            f"{'it' if len(given) == 1 else 'them'} in {inputs[0]} instead")
        loaded = load_spec(inputs[0])
        return loaded.spec, loaded.base, loaded
    for p in inputs:
        if is_spec(p):
            raise UserError(f"{p} is a batch spec: give it alone, without problem files")
    return short_spec(inputs, options), Path.cwd(), None
