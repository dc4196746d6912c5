"""Deck overrides: ``{"layers[1].x[1]": 0.02, "materials.steel.Y": 1e9}`` applied to the
TOML data before validation (``parse_deck(..., overrides=...)``, the sweep parameters).

A path is names and ``[index]`` joined by dots, list indices 0-based; each step is
checked against the deck models, so a misspelt name gets a suggestion.
"""

from __future__ import annotations

import re
import types
import typing
from typing import Any, Union

import numpy as np

from .. import materials as mats
from ..errors import InputError
from .messages import suggest
from .models import DeckModel, is_model, union_members, unwrap

__all__ = ["apply_override", "plain"]

_TOKEN = re.compile(r"(?:^|\.)([A-Za-z_][A-Za-z0-9_-]*)|\[(\d+)\]")


def _parse_path(path: str, src: str) -> list:
    tokens: list = []
    pos = 0
    while pos < len(path):
        match = _TOKEN.match(path, pos)
        if not match or (pos > 0 and match.group(1) and path[pos] != "."):
            raise InputError(f"{src}: override '{path}': not a deck path (expected names and "
                             "[index] joined by dots, e.g. layers[1].x[1])")
        tokens.append(match.group(1) if match.group(1) is not None else int(match.group(2)))
        pos = match.end()
    if not tokens or not isinstance(tokens[0], str):
        raise InputError(f"{src}: override '{path}': not a deck path")
    return tokens


def plain(value: Any) -> Any:
    """numpy scalars/arrays -> Python values (TOML data is plain Python)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    return value


def _schema_child(ann: Any, token: Any, raw_node: Any) -> tuple[bool, Any, list]:
    """(ok, child annotation, candidate names) for one step of an override path."""
    ann = unwrap(ann)
    if is_model(ann):
        fields_ = list(ann.model_fields)
        if token in ann.model_fields:
            return True, ann.model_fields[token].annotation, fields_
        return False, None, fields_
    origin = typing.get_origin(ann)
    if origin in (Union, types.UnionType):
        members = union_members(ann)
        # pick the member the raw data selects, else any member having the key
        tag = None
        if isinstance(raw_node, dict):
            tag = raw_node.get("kind") or ("base" if "base" in raw_node else raw_node.get("model"))
        chosen = [members[tag]] if tag in members else list(members.values())
        names: list = []
        for member in chosen:
            ok, child, cands = _schema_child(member, token, raw_node)
            if ok:
                return True, child, cands
            names += cands
        return False, None, sorted(set(names))
    if origin in (list, tuple):
        if isinstance(token, int):
            args = typing.get_args(ann)
            return True, args[0] if args else Any, []
        return False, None, []
    if origin is dict:
        if isinstance(token, str):
            return True, typing.get_args(ann)[1], []
        return False, None, []
    return False, None, []


def apply_override(raw: dict, path: str, value: Any, src: str) -> None:
    tokens = _parse_path(path, src)
    ann: Any = DeckModel
    node: Any = raw
    shown = ""
    for i, token in enumerate(tokens):
        last = i == len(tokens) - 1
        ok, child_ann, candidates = _schema_child(ann, token, node)
        label = f"{shown}[{token}]" if isinstance(token, int) else (
            f"{shown}.{token}" if shown else token)
        if not ok:
            hint = suggest(token, candidates) if isinstance(token, str) else ""
            where = f"'{shown}'" if shown else "the deck"
            raise InputError(f"{src}: override '{path}': {where} has no key "
                             f"'{token}'{hint}")
        if isinstance(token, int):
            if not isinstance(node, list) or token >= len(node):
                size = len(node) if isinstance(node, list) else 0
                raise InputError(f"{src}: override '{path}': no {label} in the deck "
                                 f"('{shown}' has {size} entr{'y' if size == 1 else 'ies'})")
            if last:
                node[token] = value
                return
            node = node[token]
        else:
            if not isinstance(node, dict):
                raise InputError(f"{src}: override '{path}': '{shown}' is not a table")
            if last:
                node[token] = value
                return
            if token not in node:
                nxt = tokens[i + 1]
                if isinstance(nxt, int):
                    raise InputError(f"{src}: override '{path}': no {label} in the deck")
                if shown == "materials" and token in mats.LIBRARY:
                    node[token] = {"base": token}  # override a built-in in place
                elif shown == "materials" or shown.startswith(("layers", "probes")):
                    raise InputError(f"{src}: override '{path}': no {label} in the deck")
                else:
                    node[token] = {}
            node = node[token]
        ann = child_ann
        shown = label
