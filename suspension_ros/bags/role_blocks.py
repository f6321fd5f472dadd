"""A run bag's loop messages decoded a block at a time: numpy where the layout is fixed.

:class:`RoleBlockDecoder` turns each :class:`~suspension_ros.bags.raw_blocks.RawBlock` into a
:class:`RoleBlock`: every message's role and header stamp, and each role's channel values (the
values :func:`~suspension_ros.bags.roles.decode_message` gives) as one array. Per connection it
keeps the few layouts its messages came in (:mod:`suspension_ros.bags.fixed_layout`); messages
of a known layout are read with numpy at fixed offsets, and where in the layout each value sits
was learnt by running the role's own extractor on a probe message
(:func:`~suspension_ros.bags.fixed_layout.probe_message`), so the contract's rules (entries by
name, the first of a repeated name, zeros for an empty array, NaN for a channel a model lacks)
are the extractor's, not written twice. Every other message (another layout, a layout whose
probe the extractor refuses, big endian, rclpy's trailing padding, damage) is decoded one by one
by ``decode_message``, in log order, with its errors. No rclpy here.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.typesys.store import Typestore

from suspension_ros.bags import fixed_layout as fl
from suspension_ros.bags.raw_blocks import RawBlock
from suspension_ros.bags.roles import (
    EXTRACTORS,
    ROLE_CHANNELS,
    ROLES,
    actuator_named,
    decode_message,
    deserialize_cdr_tolerant,
)

__all__ = ['ACTUATOR', 'ROLE_ORDER', 'RoleBlock', 'RoleBlockDecoder']

#: The roles in a fixed order: :attr:`RoleBlock.role` indexes it.
ROLE_ORDER: tuple[str, ...] = tuple(ROLES)
#: The role whose messages carry the actuator's own named channels.
ACTUATOR = 'actuator_state'


@dataclass(frozen=True)
class RoleBlock:
    """The loop messages of one block, decoded.

    Attributes
    ----------
    first_index : int
        Messages of the bag before this block (:attr:`RawBlock.first_index`).
    role : ndarray of int64, shape (n,)
        Each message's role, an index into :data:`ROLE_ORDER`.
    stamps : ndarray of int64, shape (n,)
        Each message's header stamp, ns.
    values : dict of str to ndarray
        Role -> the values of ``ROLE_CHANNELS[role]`` of its messages in log order, shape
        (messages of the role, channels).
    named : dict of str to ndarray
        The actuator's own channels (``mass_flow_kg_s`` ...) -> value per actuator message, NaN
        where a message lacks it; in the order the names first appear.
    padded : ndarray of bool, shape (n,)
        Each message read only with the tolerant CDR path (rclpy's trailing padding).
    """

    first_index: int
    role: np.ndarray
    stamps: np.ndarray
    values: dict[str, np.ndarray]
    named: dict[str, np.ndarray]
    padded: np.ndarray

    def __len__(self) -> int:
        return int(self.role.size)

    def stamps_of(self, role: str) -> np.ndarray:
        """Header stamps of ``role``'s messages, in log order."""
        return self.stamps[self.role == ROLE_ORDER.index(role)]


@dataclass(frozen=True)
class _Plan:
    """One layout of a connection and where its role's values sit in it."""

    layout: fl.FixedLayout
    values: fl.Columns
    named: tuple[str, ...]
    named_values: fl.Columns | None


def _planner(role: str) -> Callable[[fl.FixedLayout, Any], _Plan | None]:
    """What ``role``'s reader makes of a layout: where its values and named channels sit."""

    def plan(layout: fl.FixedLayout, probe: Any) -> _Plan | None:
        try:
            values = EXTRACTORS[role](probe)
            named = actuator_named(probe) if role == ACTUATOR else {}
        except (KeyError, IndexError):  # an entry the contract needs is missing: its error, later
            return None
        return _Plan(
            layout,
            fl.Columns.of(layout, tuple(values)),
            tuple(named),
            fl.Columns.of(layout, tuple(named.values())) if named else None,
        )

    return plan


class RoleBlockDecoder:
    """Decodes the loop messages of a bag block by block (module docstring).

    Parameters
    ----------
    path : Path
        The bag, for error messages.
    store : Typestore
        The open bag's typestore (for the messages decoded one by one).
    connections : sequence of rosbags Connection
        The connections :attr:`RawBlock.connection` indexes.
    role_of : mapping of str to str
        Topic -> role.

    Attributes
    ----------
    padded_messages : int
        Messages read only with the tolerant CDR path so far.
    bulk_messages : int
        Messages decoded at fixed offsets so far (the rest were decoded one by one).
    """

    def __init__(
        self,
        path: Path,
        store: Typestore,
        connections: Sequence[Any],
        role_of: Mapping[str, str],
    ) -> None:
        self.path = path
        self._deserialize = functools.partial(deserialize_cdr_tolerant, store)
        self._connections = list(connections)
        self._roles = [role_of[c.topic] for c in self._connections]
        self._role_index = np.asarray([ROLE_ORDER.index(r) for r in self._roles], dtype=np.int64)
        self._layouts = [
            fl.LayoutCache(c.msgtype, _planner(r)) for c, r in zip(self._connections, self._roles)
        ]
        self.padded_messages = 0
        self.bulk_messages = 0

    def decode(self, raw: RawBlock) -> RoleBlock:
        """The block's messages decoded (the bulk where it can, one by one where not).

        Raises
        ------
        BagError
            A message decoded one by one cannot be decoded or does not follow its role's contract
            (the first such message in log order).
        """
        n = len(raw)
        role = self._role_index[raw.connection]
        stamps = np.zeros(n, dtype=np.int64)
        padded_at = np.zeros(n, dtype=bool)
        rank = np.zeros(n, dtype=np.int64)  # each message's row among its role's
        values: dict[str, np.ndarray] = {}
        for i, name in enumerate(ROLE_ORDER):
            at = np.flatnonzero(role == i)
            rank[at] = np.arange(at.size)
            values[name] = np.empty((at.size, len(ROLE_CHANNELS[name])), dtype=float)
        n_actuator = values[ACTUATOR].shape[0]
        named: dict[str, np.ndarray] = {}
        first_seen: dict[str, tuple[int, int]] = {}

        def add_named(name: str, rows: np.ndarray, column: np.ndarray, where: tuple[int, int]):
            if name not in named:
                named[name] = np.full(n_actuator, np.nan)
            named[name][rows] = column
            first_seen[name] = min(first_seen.get(name, where), where)

        rest = []
        for k in np.unique(raw.connection).tolist():
            where = np.flatnonzero(raw.connection == k)
            found, left = self._layouts[k].split(raw.buf, raw.start[where], raw.size[where])
            groups = [(plan, where[hit]) for plan, hit in found]
            rest.append(where[left])
            r = self._roles[k]
            for plan, at in groups:
                starts = raw.start[at]
                stamps[at] = fl.stamps(raw.buf, starts)
                values[r][rank[at]] = plan.values.read(raw.buf, starts)
                if plan.named_values is not None:
                    columns = plan.named_values.read(raw.buf, starts)
                    for j, name in enumerate(plan.named):
                        add_named(name, rank[at], columns[:, j], (int(at[0]), j))
                self.bulk_messages += int(at.size)
        for i in np.sort(np.concatenate(rest)).tolist() if rest else []:
            k = int(raw.connection[i])
            connection = self._connections[k]
            message, padded, stamp_ns, row = decode_message(
                self.path,
                self._deserialize,
                connection,
                int(raw.log_ns[i]),
                raw.data(i),
                self._roles[k],
            )
            self.padded_messages += padded
            padded_at[i] = padded
            stamps[i] = stamp_ns
            values[self._roles[k]][rank[i]] = row
            if self._roles[k] == ACTUATOR:
                for j, (name, value) in enumerate(actuator_named(message).items()):
                    add_named(name, np.asarray([rank[i]]), np.asarray([value]), (i, j))
        order = sorted(named, key=lambda name: first_seen[name])
        named = {m: named[m] for m in order}
        return RoleBlock(raw.first_index, role, stamps, values, named, padded_at)
