"""The type stubs (`__init__.pyi`) rendered from the parameter registry, so that every model
parameter is a named keyword of `simulate` and `trace` (completion, and a type checker's check
of a misspelt name) with its unit, default and range in the docstring.

`python -m wiperjump._stubs > crates/wiper-py/python/wiperjump/__init__.pyi` writes them; a
test checks that the shipped stubs are this rendering of `wiperjump.params()`.
"""
from __future__ import annotations

HEAD = '''import os
from typing import Any, Optional, Union

import pandas
import polars
import pyarrow

Spec = Union[dict, str, os.PathLike]
RESULTS_VERSION: int
__version__: str

class WiperJumpError(OSError): ...

def params() -> list[dict[str, Any]]: ...
def columns() -> list[dict[str, str]]: ...
def units() -> dict[str, str]: ...
'''

SIMULATE = '''def simulate(*, t_end: Optional[float] = ..., cycles: Optional[float] = ..., after_jump: str = ...,
             method: Optional[str] = ..., rtol: Optional[float] = ..., atol: Optional[float] = ...,
             profile: Optional[list[tuple[float, float]]] = ..., solver: Optional[dict[str, Any]] = ...,
             contact: Union[str, dict[str, Any], None] = ...,
{params}) -> dict[str, Any]:
    """One run from the static equilibrium; its summary as `sweep simulate` prints it.

    Parameters (unit; Table 1 default; range):
{doc}
    """
'''

TRACE = '''def trace(*, dt: float = ..., t_end: Optional[float] = ..., cycles: Optional[float] = ...,
          after_jump: str = ..., method: Optional[str] = ..., rtol: Optional[float] = ...,
          atol: Optional[float] = ..., profile: Optional[list[tuple[float, float]]] = ...,
          solver: Optional[dict[str, Any]] = ..., contact: Union[str, dict[str, Any], None] = ...,
{params}) -> pyarrow.Table:
    """One run's trace as a pyarrow.Table (a point every `dt` seconds and at every event);
    parameters as `simulate`'s."""
'''

TAIL = '''def run(spec: Spec, out: Union[str, os.PathLike, None] = ..., *, jobs: Optional[int] = ...,
        shard: Optional[str] = ..., resume: Optional[bool] = ..., force: bool = ...) -> str: ...
def boundary(spec: Spec, out: Union[str, os.PathLike, None] = ..., *, jobs: Optional[int] = ...,
             shard: Optional[str] = ..., resume: Optional[bool] = ..., force: bool = ...) -> str: ...
def status(out: Union[str, os.PathLike]) -> dict[str, Any]: ...
def summary(out: Union[str, os.PathLike], outputs: Union[str, tuple[str, ...]] = ...) -> list[dict[str, Any]]: ...
def report(out: Union[str, os.PathLike], to: Union[str, os.PathLike, None] = ...) -> str: ...
def load(out: Union[str, os.PathLike], *, frame: str = ...) -> tuple[Union[polars.DataFrame, pandas.DataFrame], dict[str, Any]]: ...
'''


def render(params: list[dict]) -> str:
    """The stubs for the parameters `params` (`wiperjump.params()`)."""
    indent = " " * 13
    names = ",\n".join(f"{indent}{p['name']}: float = ..." for p in params)
    doc = "\n".join(
        f"    {p['name']}: {p['unit'] or '-'}; {p['default']!r}; {p['range']}. {' '.join(p['doc'].split())}"
        for p in params
    )
    trace_names = names.replace(indent, " " * 10)
    return HEAD + SIMULATE.format(params=names, doc=doc) + TRACE.format(params=trace_names) + TAIL


if __name__ == "__main__":
    import wiperjump

    print(render(wiperjump.params()), end="")
