"""The planning state, in two encodings: facts by predicate, a trail, and a content digest.

Both keep each predicate's facts in insertion order (newest last).  A change trail is rolled
back on backtracking; it also holds variable bindings, so one ``undo(mark)`` restores both.
``digest()`` identifies the state's content (the sums of its facts' hashes and of their
squares, kept up to date on every change), and ``facts_id(pred)`` one predicate's facts in
their order, so the prover can reuse an answer wherever the same facts come back, on whatever
path.  A goal's candidate facts (``candidates``) are where the two differ:

- ``State`` ("indexed") keeps, beside the facts, an index on each of the first three arguments
  (a list argument by its head and second or third item), updated on every change; a goal
  looks up the keys its bound arguments give and reads the smallest index.
- ``PlainState`` ("plain") keeps nothing but the facts: a goal scans its predicate's facts and
  keeps those equal to it at every bound atom (an argument, or an item of a list argument).

SHOP3 checks every problem under two state representations, and so do the tests (the same
plans from both): a wrong index and a wrong scan would have to go wrong alike to pass.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from plev_cli.shop2.terms import UNB, Compound, Dotted, Env, Slot, Trail, Var, deref, unify

Atom = tuple[object, ...]          # a ground fact (PRED arg...)
IndexKey = tuple[object, ...]      # (pred, position, arg) or (pred, position, "#", head[, j, item])

INDEXED_POSITIONS = 3
POSITIONS = tuple(range(1, INDEXED_POSITIONS + 1))
INTERNED_LIMIT = 20_000


class State:
    """Facts by predicate, insertion-ordered (newest last), with per-argument indexes.

    ``by_arg[(pred, position, key)]`` holds the facts whose argument at ``position`` (1–3) has
    that key: the argument itself, or for a list argument ``("#", head)`` and
    ``("#", head, second)``.  Every index dict sees the same inserts and removals as
    ``by_pred``, so any of them lists its facts in state order."""

    __slots__ = ("by_pred", "by_arg", "trail", "sum1", "sum2", "pred_ids", "interned", "next_id", "order_reads",
                 "watched")

    def __init__(self, facts: Iterable[Atom] = ()) -> None:
        self.by_pred: dict[object, dict[Atom, None]] = {}
        self.by_arg: dict[IndexKey, dict[Atom, None]] = {}
        self.trail: Trail = []
        self.sum1 = self.sum2 = 0
        self.pred_ids: dict[object, int] = {}       # predicate → id of its facts in order (while unchanged)
        self.interned: dict[tuple[Atom, ...], int] = {}   # facts in order → their id
        self.next_id = 0
        # enumerations whose answers' order followed the facts' order: of two or more facts of a
        # watched predicate (None: every predicate); see reuse.py
        self.order_reads = 0
        self.watched: frozenset[object] | None = None
        for fact in facts:
            if not self.contains(fact):
                self._insert(fact)
                self._count(fact, 1)

    def _count(self, atom: Atom, sign: int) -> None:
        self.pred_ids.pop(atom[0], None)
        h = hash(atom)
        self.sum1 += sign * h
        self.sum2 += sign * h * h

    def digest(self) -> tuple[int, int]:
        """The state's content, as a key (equal facts give equal digests, on any path)."""
        return self.sum1, self.sum2

    def facts_id(self, pred: object) -> int:
        """An id of the predicate's facts in their order: equal ids, equal facts in equal order
        (ids are never reused; at most INTERNED_LIMIT orders are remembered)."""
        known = self.pred_ids.get(pred)
        if known is None:
            facts = tuple(self.by_pred.get(pred, ()))
            known = self.interned.get(facts)
            if known is None:
                if len(self.interned) >= INTERNED_LIMIT:
                    self.interned.clear()
                known = self.interned[facts] = self.next_id
                self.next_id += 1
            self.pred_ids[pred] = known
        return known

    def _insert(self, atom: Atom) -> None:
        facts = self.by_pred.get(atom[0])
        if facts is None:
            facts = self.by_pred[atom[0]] = {}
        facts[atom] = None
        by_arg = self.by_arg
        for key in _arg_keys(atom):
            indexed = by_arg.get(key)
            if indexed is None:
                indexed = by_arg[key] = {}
            indexed[atom] = None

    def _remove(self, atom: Atom) -> None:
        del self.by_pred[atom[0]][atom]
        by_arg = self.by_arg
        for key in _arg_keys(atom):
            del by_arg[key][atom]

    def contains(self, atom: Atom) -> bool:
        facts = self.by_pred.get(atom[0])
        return facts is not None and atom in facts

    def add(self, atom: Atom) -> None:
        if not self.contains(atom):
            self._insert(atom)
            self._count(atom, 1)
            self.trail.append(("+", atom))

    def delete(self, atom: Atom) -> None:
        if self.contains(atom):
            self._remove(atom)
            self._count(atom, -1)
            self.trail.append(("-", atom))

    def undo(self, mark: int) -> None:
        """Roll facts and bindings back to trail length ``mark``."""
        trail = self.trail
        while len(trail) > mark:
            entry = trail.pop()
            if type(entry) is Var:
                entry.val = UNB
            elif entry[0] == "+":
                self._remove(entry[1])
                self._count(entry[1], -1)
            else:
                self._insert(entry[1])   # SHOP3 pushes a restored fact to the front: newest
                self._count(entry[1], 1)

    def atoms(self) -> list[Atom]:
        self.order_reads += 1
        return [a for facts in self.by_pred.values() for a in facts]

    def candidates(self, pred: object, vals: list[object], env: Env) -> Iterable[Atom]:
        """Facts of ``pred`` that may match a goal with these argument values (a constant, a
        variable's value or an unbound ``Var``, a list pattern), newest first, from the smallest
        index among the keys every match must have."""
        best = None
        by_arg = self.by_arg
        for key in goal_keys(pred, vals, env):
            indexed = by_arg.get(key)
            if not indexed:
                return ()
            if best is None or len(indexed) < len(best):
                best = indexed
        if best is None:
            best = self.by_pred.get(pred)
        if not best:
            return ()
        if len(best) > 1 and (self.watched is None or pred in self.watched):
            self.order_reads += 1
        return reversed(best)


class PlainState(State):
    """The second state encoding: each predicate's facts in one insertion-ordered collection and
    nothing else - no argument index to keep up on a change.  A goal's candidates come from a scan
    of its predicate's facts (newest first), one pass per bound atom of the goal (an argument's
    value, or an item of a list argument), each keeping the facts equal to it there; the prover
    matches what is left.  Tests demand the same plans as the indexed encoding's."""

    __slots__ = ()

    def _insert(self, atom: Atom) -> None:
        facts = self.by_pred.get(atom[0])
        if facts is None:
            facts = self.by_pred[atom[0]] = {}
        facts[atom] = None

    def _remove(self, atom: Atom) -> None:
        del self.by_pred[atom[0]][atom]

    def candidates(self, pred: object, vals: list[object], env: Env) -> Iterable[Atom]:
        facts = self.by_pred.get(pred)
        if not facts:
            return ()
        if len(facts) > 1 and (self.watched is None or pred in self.watched):
            self.order_reads += 1   # the answers follow the facts' order (counted before the scan: the safe side)
        checks = _scan_checks(vals, env)
        if not checks:
            return reversed(facts)
        found: Iterable[Atom] = reversed(facts)
        try:   # a pass per check; a fact that passes may still fail to match, but no match fails
            for i, j, v in checks:
                if j < 0:
                    found = [f for f in found if f[i] == v]
                else:
                    found = [f for f in found if f[i][j] == v]  # type: ignore[index]
        except (LookupError, TypeError):   # a fact shorter than the goal, an argument no list: each in full
            size = len(vals) + 1
            found = [f for f in reversed(facts)
                     if len(f) == size and all(_passes(f[i], j, v) for i, j, v in checks)]
        return found


def _passes(arg: object, j: int, v: object) -> bool:
    if j < 0:
        return arg == v
    return type(arg) is tuple and len(arg) > j and arg[j] == v


_NOT_ATOMS = (Var, Compound, tuple, Dotted, Slot)   # values a scan cannot compare with ==


def _scan_checks(vals: list[object], env: Env) -> list[tuple[int, int, object]]:
    """What every fact matching the goal has, as (argument, item, atom): the argument equals
    the atom (item -1), or it is a list whose item has that value - for each argument that is
    an atom, and each item of a list argument that is one or a variable bound to one."""
    checks: list[tuple[int, int, object]] = []
    i = 0
    for val in vals:
        i += 1
        if isinstance(val, (Compound, tuple)):
            items: tuple[object, ...] = val.items if isinstance(val, Compound) else val
            for j, x in enumerate(items):
                if type(x) is Slot:
                    x = deref(env[x.i])
                if type(x) not in _NOT_ATOMS:
                    checks.append((i, j, x))
        elif type(val) not in _NOT_ATOMS:
            checks.insert(0, (i, -1, val))   # an argument's own value first: the cheaper test
    return checks


STATE_ENCODINGS: dict[str, type[State]] = {"indexed": State, "plain": PlainState}


def _arg_keys(atom: Atom) -> Iterator[IndexKey]:
    pred = atom[0]
    for pos, arg in zip(POSITIONS, atom[1:]):
        if type(arg) is not tuple:
            yield (pred, pos, arg)
        elif arg and type(arg[0]) is str:
            yield (pred, pos, "#", arg[0])
            for j in (1, 2):
                if j < len(arg) and type(arg[j]) is not tuple:
                    yield (pred, pos, "#", arg[0], j, arg[j])


def goal_keys(pred: object, vals: list[object], env: Env) -> list[IndexKey]:
    """Index keys that every fact matching the (partially bound) goal arguments must have."""
    keys: list[IndexKey] = []
    for pos, val in zip(POSITIONS, vals):
        tv = type(val)
        if type(val) is Compound or type(val) is tuple:
            items = val.items if type(val) is Compound else val
            if not items or type(items[0]) is not str:
                continue
            head = items[0]
            sub: IndexKey | None = None
            for j in (1, 2):
                if j < len(items):
                    x = items[j]
                    if type(x) is Slot:
                        x = deref(env[x.i])
                    if type(x) not in (tuple, Var, Compound, Dotted):
                        sub = (pred, pos, "#", head, j, x)
                        break
            keys.append(sub or (pred, pos, "#", head))
        elif tv is not Var and tv is not Dotted:
            keys.append((pred, pos, val))
    return keys


def match_pattern(args: tuple[object, ...], fact: Atom, env: Env, trail: Trail) -> bool:
    """Match compiled argument patterns against a ground fact's arguments (a variable's chain
    and a constant are matched here, a list pattern by ``match_term``)."""
    if len(args) != len(fact) - 1:
        return False
    i = 0
    for pattern in args:
        i += 1
        val = fact[i]
        if type(pattern) is Slot:
            x = env[pattern.i]
            while type(x) is Var:
                bound = x.val
                if bound is UNB:
                    x.val = val
                    trail.append(x)
                    break
                x = bound
            else:
                if x != val and not (type(x) in (tuple, Dotted) and unify(x, val, trail)):
                    return False
        elif type(pattern) is Compound:
            if not match_term(pattern, val, env, trail):
                return False
        elif pattern != val:
            return False
    return True


def match_term(pattern: object, val: object, env: Env, trail: Trail) -> bool:
    """Match one compiled pattern against a ground value, binding the pattern's variables."""
    if type(pattern) is Slot:
        x = deref(env[pattern.i])
        if type(x) is Var:
            x.val = val
            trail.append(x)
            return True
        if x == val:
            return True
        return type(x) in (tuple, Dotted) and unify(x, val, trail)
    if type(pattern) is Compound:
        if type(val) is not tuple:
            return False
        items = pattern.items
        n = len(items)
        if pattern.tail is None:
            if len(val) != n:
                return False
        elif len(val) < n:
            return False
        for j in range(n):
            if not match_term(items[j], val[j], env, trail):
                return False
        return pattern.tail is None or match_term(pattern.tail, val[n:], env, trail)
    return pattern == val
