"""PlanLift: a plan's sequence round-trips to the very house the builder
made (synthetic and real plans); the grammar keeps every outline a simple
ring, every room inside its exterior and outside the other rooms, and the
room program exact; a tiny model memorizes three plans, samples them back
at temperature 0, with and without the cache, and the same seed gives the
same bytes; resume is exact; an unraisable plan is a listed invalid sample."""

from __future__ import annotations

import numpy as np
import pytest

from housewire_data.build.house import BuildParams, build_house, raise_outlines
from housewire_data.format.dataset import read_dataset, write_dataset
from housewire_data.format.errors import GeometryError
from tests.helpers import log_rows

STEPS = 80
SETTINGS = {"plan.dim": 64, "plan.depth": 2, "plan.heads": 2, "plan.max_tokens": 96,
            "train_planlift.lr": 3e-3, "train_planlift.warmup_steps": 10, "train_planlift.augment": False,
            "train_planlift.log_every": 10, "train_planlift.checkpoint_every": 10_000,
            "train_planlift.batch_size": 3}


def planlift_config(steps: int = STEPS, **over):
    from housewire_model.planlift.config import load_planlift_config

    return load_planlift_config("tiny", {**SETTINGS, "train_planlift.steps": steps, **over})


def raised(plan, house):
    """``plan`` raised by the builder with the parameters ``house`` was built with (the defaults)."""
    ext, rooms = plan.as_builder_input()
    return raise_outlines(ext, rooms, house.source, BuildParams(roof=house.roof_style))


def test_sequence_round_trips_to_the_built_house(tiny_dataset):
    from housewire_model.planlift.outlines import house_outlines, transform_plan
    from housewire_model.planlift.tokens import END, TYPE_BASE, plan_tokens, tokens_plan

    for house in read_dataset(tiny_dataset):
        plan = house_outlines(house)
        seq = plan_tokens(plan)
        assert seq[-1] == END and (seq[:-1] != END).all()
        # one token per corner, one per room
        assert len(seq) == len(plan.exterior) + sum(len(xy) + 1 for xy, _ in plan.rooms) + 1
        assert [t - TYPE_BASE for t in seq if TYPE_BASE <= t < END] == [t for _, t in plan.rooms]
        back = tokens_plan(seq)
        assert back.equals(plan)
        assert raised(back, house).equals(house)  # walls, rooms, roof, labels: every byte
        for k in range(8):  # the grid's symmetries are plans too, and k then its inverse is the plan
            turned = transform_plan(plan, k)
            assert tokens_plan(plan_tokens(turned)).equals(turned)
        assert transform_plan(transform_plan(plan, 1), 3).equals(plan)
        assert transform_plan(transform_plan(plan, 5), 5).equals(plan)


def test_sequence_round_trips_real_plans(real_plans_dir):
    from housewire_data.plans.rplan import read_plan
    from housewire_model.planlift.outlines import house_outlines
    from housewire_model.planlift.tokens import plan_tokens, tokens_plan

    files = sorted(real_plans_dir.glob("*.png"))
    for f in files:
        house, _ = build_house(read_plan(f))
        plan = tokens_plan(plan_tokens(house_outlines(house)))
        assert raised(plan, house).equals(house), f.name


def test_house_outlines_refuse_what_no_plan_raised():
    from housewire_model.planlift.outlines import house_outlines
    from tests.helpers import box_house

    with pytest.raises(GeometryError):
        house_outlines(box_house())


def test_tokens_plan_refuses_sequences_outside_the_grammar():
    from housewire_model.planlift.tokens import END, TYPE_BASE, tokens_plan

    ext = [10, 10, 20, 20]  # a 10 x 10 square: (10, 10) (20, 10) (20, 20) (10, 20)
    room = [TYPE_BASE + 3, 12, 12, 18, 18]
    assert len(tokens_plan(np.array(ext + room + [END])).rooms) == 1
    with pytest.raises(GeometryError, match="without rooms"):
        tokens_plan(np.array(ext + [END]))
    with pytest.raises(GeometryError, match="even number"):
        tokens_plan(np.array(ext + room[:-1] + [END]))
    with pytest.raises(GeometryError, match="coincide"):
        tokens_plan(np.array([10, 10, 10, 20] + room + [END]))


def _random_walk(grammar, rng, steps):
    """Drive a grammar with tokens drawn uniformly among the allowed ones: a type or end token, where one is
    allowed, with probability 0.7; a room's side of at most 12 pixels, where one is allowed, with probability
    0.8 (so that rooms leave space to the next). Returns the tokens."""
    from housewire_model.planlift.tokens import TYPE_BASE

    for _ in range(steps):
        ok = np.flatnonzero(grammar.allowed())
        marks = ok[ok >= TYPE_BASE]
        if grammar.j >= 2 and grammar.rooms:  # rooms: mostly short sides; the exterior: any
            here = grammar.c if grammar.j % 2 == 0 else grammar.r
            near = ok[(ok < TYPE_BASE) & (np.abs(ok - here) <= 12)]
        else:
            near = ok[(ok < TYPE_BASE)]
        if len(marks) and rng.random() < 0.7:
            ok = marks
        elif len(near) and rng.random() < 0.8:
            ok = near
        t = int(rng.choice(ok))
        grammar.push(t)
        if grammar.done:
            break
    return np.asarray(grammar.tokens)


def test_grammar_keeps_rings_simple_rooms_inside_and_apart():
    import shapely

    from housewire_model.planlift.grammar import PlanGrammar, fill_ring
    from housewire_model.planlift.tokens import END, TYPE_BASE, tokens_plan

    rng = np.random.default_rng(0)
    closed = 0
    for _ in range(30):
        g = PlanGrammar(max_tokens=60, max_rooms=4, max_corners=12)
        seq = _random_walk(g, rng, 60)
        t = list(seq)
        if g.cut:  # a walk stuck or cut short: its last outline is open, the others closed
            marks = [i for i, v in enumerate(t) if TYPE_BASE <= v < END]
            t = t[: marks[-1]] if marks else []
        else:
            t = t[: t.index(END)]
        try:
            plan = tokens_plan(np.array(t + [END]))
        except GeometryError:
            continue  # no room closed
        # every outline closed by a type or end token is a valid simple ring inside the exterior
        ext = fill_ring(plan.exterior)
        assert shapely.Polygon(plan.exterior).is_valid
        taken = np.zeros_like(ext)
        for xy, _ in plan.rooms:
            assert shapely.Polygon(xy).is_valid and shapely.Polygon(xy).area > 0
            room = fill_ring(xy)
            assert (room <= ext).all()  # inside the exterior, boundary included
            assert not (room & taken).any()  # apart from the earlier rooms
            taken |= room
            closed += 1
    assert closed >= 10


def test_room_program_is_obeyed_by_construction(tiny_dataset):
    """Each built plan's outlines replayed through the grammar with a room program: at every place a room
    may begin, exactly the types that exceed no asked count are allowed, and the end exactly where every
    asked count is reached; a room of a masked type becomes one of an allowed type."""
    from housewire_data.condition import ROOM_CLASS_CODES
    from housewire_model.planlift.grammar import PlanGrammar
    from housewire_model.planlift.outlines import house_outlines
    from housewire_model.planlift.tokens import END, N_TYPES, TYPE_BASE, plan_tokens

    asked = {"bedroom": 2, "bathroom": 1}
    rng = np.random.default_rng(1)
    ended = unended = 0
    for house in read_dataset(tiny_dataset):
        seq = plan_tokens(house_outlines(house))
        g = PlanGrammar(asked)
        counts = dict.fromkeys(asked, 0)
        for t in seq:
            ok = g.allowed()
            if t >= TYPE_BASE:  # a room begins here, or the plan ends
                want = np.array([all(counts[k] < n for k, n in asked.items() if c in ROOM_CLASS_CODES[k])
                                 for c in range(N_TYPES)])
                want &= g._next_room_fits()  # and only where a room still fits
                assert (ok[TYPE_BASE:TYPE_BASE + N_TYPES] == want).all()
                complete = counts == asked
                assert ok[END] == complete
                if t == END and not complete:  # the plan has too few rooms for the program: it cannot end
                    unended += 1
                    break
                if t != END and not ok[t]:
                    t = TYPE_BASE + int(rng.choice(np.flatnonzero(want)))
                if t != END:
                    for k in asked:
                        counts[k] += (t - TYPE_BASE) in ROOM_CLASS_CODES[k]
            assert ok[t], t
            g.push(t)
        else:
            assert g.done and not g.cut and counts == asked
            ended += 1
    assert ended >= 5 and ended + unended == 20


def test_missing_asked_rooms_keep_their_places(tiny_dataset):
    """With a room program and a room limit, once the places left are only enough for the asked rooms still
    missing, only types that count for them are allowed (so a plan never runs out of places before its
    program); elsewhere every type within the counts; and every plan so replayed ends with its program."""
    from housewire_data.condition import ROOM_CLASS_CODES
    from housewire_model.planlift.grammar import PlanGrammar
    from housewire_model.planlift.outlines import house_outlines
    from housewire_model.planlift.tokens import END, N_TYPES, TYPE_BASE, plan_tokens

    asked = {"bathroom": 2, "kitchen": 1}
    rng = np.random.default_rng(2)
    forced = ended = 0
    for house in read_dataset(tiny_dataset):
        seq = list(plan_tokens(house_outlines(house)))
        places = sum(t >= TYPE_BASE for t in seq) - 1  # rooms of this plan: the limit
        if places < 3:
            continue
        g = PlanGrammar(asked, max_rooms=places)
        counts = dict.fromkeys(asked, 0)
        for t in seq:
            ok = g.allowed()
            if TYPE_BASE <= t < END:
                missing = sum(n - counts[k] for k, n in asked.items())
                within = np.array([all(counts[k] < n for k, n in asked.items() if c in ROOM_CLASS_CODES[k])
                                   for c in range(N_TYPES)])
                helps = np.array([any(c in ROOM_CLASS_CODES[k] and counts[k] < n for k, n in asked.items())
                                  for c in range(N_TYPES)])
                assert g._next_room_fits()  # the plan's own next room
                tight = g.rooms + 1 + missing > places
                want = within & helps if tight and missing else within
                assert (ok[TYPE_BASE:TYPE_BASE + N_TYPES] == want).all(), (g.rooms, places, counts)
                forced += bool(tight and missing and (want != within).any())
                t = TYPE_BASE + int(rng.choice(np.flatnonzero(want)))
                for k in asked:
                    counts[k] += (t - TYPE_BASE) in ROOM_CLASS_CODES[k]
            assert ok[t], t
            g.push(t)
        assert g.done and not g.cut and counts == asked  # the program complete in the plan's own places
        ended += 1
    assert forced >= 5 and ended >= 10


@pytest.fixture(scope="session")
def three_plans(tiny_dataset, tmp_path_factory):
    """A dataset whose train split is three of tiny_dataset's houses (the fewest tokens)."""
    from housewire_model.planlift.outlines import house_outlines
    from housewire_model.planlift.tokens import plan_tokens

    hs = read_dataset(tiny_dataset, "train")
    order = np.argsort([len(plan_tokens(house_outlines(h))) for h in hs], kind="stable")
    out = tmp_path_factory.mktemp("pl") / "dataset"
    write_dataset(out, {"train": hs.select(order[:3].tolist())})
    return out


@pytest.fixture(scope="session")
def planlift_run(three_plans, tmp_path_factory):
    from housewire_model.planlift.train import train_planlift

    out = tmp_path_factory.mktemp("plrun") / "run"
    train_planlift(three_plans, out, planlift_config(), device="cpu", progress=False)
    return out


def _model(run):
    from housewire_model.checkpoint import load_checkpoint
    from housewire_model.planlift.samples import build_planlift

    return build_planlift(load_checkpoint(run / "planlift" / "last.pt", kind="planlift"))[1]


def test_tiny_model_memorizes_and_samples_its_plans_back(planlift_run, three_plans):
    import torch

    from housewire_model.planlift.outlines import house_outlines
    from housewire_model.planlift.sample import sample_plan_tokens
    from housewire_model.planlift.tokens import plan_tokens

    m = _model(planlift_run)
    seqs = [plan_tokens(house_outlines(h)) for h in read_dataset(three_plans, "train")]
    T = max(len(s) for s in seqs)
    tok = torch.tensor(np.stack([np.pad(s, (0, T - len(s)), constant_values=s[-1]) for s in seqs]))
    mask = torch.tensor(np.stack([np.arange(T) < len(s) for s in seqs]))
    with torch.no_grad():
        assert m(tok, mask).accuracy > 0.9
    known = {tuple(s) for s in seqs}
    for cache in (True, False):
        got = sample_plan_tokens(m, 4, torch.Generator().manual_seed(0), temperature=0.0, cache=cache)
        assert all(tuple(s) in known for s in got)  # the argmax walks a training plan
    a = sample_plan_tokens(m, 3, torch.Generator().manual_seed(7), temperature=1.0, cache=True)
    b = sample_plan_tokens(m, 3, torch.Generator().manual_seed(7), temperature=1.0, cache=False)
    assert [s.tolist() for s in a] == [s.tolist() for s in b]


def test_redraws_draw_only_the_plans_cut_short_again(planlift_run):
    import torch

    from housewire_model.planlift.sample import sample_plan_tokens
    from housewire_model.planlift.tokens import END, TYPE_BASE

    m = _model(planlift_run)
    plain = sample_plan_tokens(m, 8, torch.Generator().manual_seed(1), temperature=3.0)
    used: list[int] = []
    again = sample_plan_tokens(m, 8, torch.Generator().manual_seed(1), temperature=3.0, redraws=2, used=used)
    cut = [s[-1] != END for s in plain]
    assert any(cut)  # at this temperature some plans get stuck
    for a, b, was_cut, n in zip(plain, again, cut, used):
        if not was_cut:  # a whole plan is never drawn again
            assert n == 0 and a.tolist() == b.tolist()
        else:  # drawn again from the outline it got stuck in: what came before it is kept
            assert 1 <= n <= 2
            marks = [i for i, v in enumerate(a) if TYPE_BASE <= v < END]
            keep = marks[-1] + 1 if marks else 0
            assert b[:keep].tolist() == a[:keep].tolist()
            assert n == 2 or b[-1] == END


def test_samples_are_valid_houses_with_shared_vertices_and_rooms_inside(planlift_run, tmp_path):
    from housewire_bench.connectivity import cvp
    from housewire_bench.faults import fault_summary
    from housewire_data.condition import classify_roof
    from housewire_data.format.samples import read_samples_manifest
    from housewire_data.validate import validate_path
    from housewire_model.planlift.samples import sample_planlift

    r = sample_planlift(planlift_run, 6, tmp_path / "s", temperature=0.5, seed=3, batch=4, progress=False,
                        roof="gable")
    assert r.written + len(r.invalid) == 6 and r.written >= 4
    assert validate_path(tmp_path / "s") == []
    houses = list(read_dataset(tmp_path / "s" / "v1"))
    assert cvp((h.vertices, h.lines) for h in houses) == (100.0, 100.0)
    faults = fault_summary(houses)
    assert all(v == 0.0 for v in faults["dangling_pct"].values()) and faults["rooms_outside_pct"] == 0.0
    assert all(h.roof_style == "gable" and classify_roof(h) == "gable" for h in houses)
    m = read_samples_manifest(tmp_path / "s")
    assert m.model == "planlift" and m.extra["roof"] == "gable" and len(m.files) == r.written
    # same seed, same bytes
    sample_planlift(planlift_run, 6, tmp_path / "t", temperature=0.5, seed=3, batch=4, progress=False, roof="gable")
    for f in m.files:
        assert (tmp_path / "s" / f).read_bytes() == (tmp_path / "t" / f).read_bytes()
    for a in sorted((tmp_path / "s" / "v1").rglob("*.npy")) + sorted((tmp_path / "s" / "v1").rglob("*.npz")):
        assert a.read_bytes() == (tmp_path / "t" / a.relative_to(tmp_path / "s")).read_bytes()


def test_condition_rooms_and_roof_are_obeyed(planlift_run, tmp_path):
    from housewire_data.condition import check_condition, parse_condition
    from housewire_data.format.samples import read_samples_manifest
    from housewire_model.planlift.samples import sample_planlift

    c = parse_condition("two bedrooms, one bathroom and a mansard roof")
    r = sample_planlift(planlift_run, 6, tmp_path / "s", temperature=1.0, seed=0, batch=6, progress=False,
                        conditions=[c])
    houses = list(read_dataset(tmp_path / "s" / "v1"))
    assert len(houses) == r.written >= 1
    for h in houses:
        got = check_condition(h, c)
        assert got["rooms"] and got["roof"], got
    assert read_samples_manifest(tmp_path / "s").conditions == [c.to_dict()] * r.written


def test_unraisable_plan_is_a_listed_invalid_sample(planlift_run, tmp_path):
    from housewire_data.format.samples import read_samples_manifest
    from housewire_data.validate import validate_path
    from housewire_model.planlift.lift import lift_plan
    from housewire_model.planlift.samples import sample_planlift
    from housewire_model.planlift.tokens import END, TYPE_BASE

    # cut at 8 tokens: never a whole plan
    r = sample_planlift(planlift_run, 3, tmp_path / "s", seed=0, progress=False, max_tokens=8)
    assert r.written == 0 and [x["index"] for x in r.invalid] == [0, 1, 2]
    assert all(x["reason"].startswith("not a plan: ") for x in r.invalid)
    assert read_samples_manifest(tmp_path / "s").invalid == r.invalid
    assert validate_path(tmp_path / "s") == []
    # a room whose ring crosses itself is a plan, which the builder refuses, with its reason
    ext = [10, 10, 60, 60]
    # (col, row): (20, 20) (40, 20) (40, 30) (30, 30) (30, 10) (20, 10): the side down column 30 crosses row 20
    cross = [TYPE_BASE + 1, 20, 20, 40, 30, 30, 10]
    lifted = lift_plan(np.array(ext + cross + [END]), 0, BuildParams())
    assert lifted.house is None and lifted.plan is not None
    assert lifted.problem == "room 1: its outline is not a valid polygon"


def test_resume_is_exact(three_plans, tmp_path):
    import torch

    from housewire_data.format.errors import UsageError
    from housewire_model.checkpoint import load_checkpoint
    from housewire_model.planlift.train import train_planlift

    cfg = planlift_config(6, **{"train_planlift.log_every": 1, "train_planlift.checkpoint_every": 3,
                                "train_planlift.augment": True})
    train_planlift(three_plans, tmp_path / "whole", cfg, device="cpu", progress=False)
    assert train_planlift(three_plans, tmp_path / "part", cfg, device="cpu", progress=False, stop_at=3).step == 3
    with pytest.raises(UsageError, match="--resume"):
        train_planlift(three_plans, tmp_path / "part", cfg, device="cpu", progress=False)
    assert train_planlift(three_plans, tmp_path / "part", cfg, resume=True, device="cpu", progress=False).step == 6
    a, b = log_rows(tmp_path / "whole" / "planlift" / "log.csv"), log_rows(tmp_path / "part" / "planlift" / "log.csv")
    assert sorted(a) == sorted(b) == list(range(6))
    assert [a[i]["loss"] for i in range(6)] == [b[i]["loss"] for i in range(6)]
    wa = load_checkpoint(tmp_path / "whole" / "planlift" / "last.pt")["model"]
    wb = load_checkpoint(tmp_path / "part" / "planlift" / "last.pt")["model"]
    assert all(torch.equal(wa[k], wb[k]) for k in wa)


def test_the_shipped_checkpoint_draws_builders_houses(tmp_path):
    from pathlib import Path

    from housewire_bench.connectivity import cvp
    from housewire_data.validate import validate_path
    from housewire_model.checkpoint import load_checkpoint
    from housewire_model.planlift.samples import sample_planlift

    ck = Path(__file__).resolve().parents[2] / "checkpoints" / "synthetic-planlift.pt"
    packed = load_checkpoint(ck, kind="planlift")
    assert packed["weights"] == "float16" and "optimizer" not in packed and packed["step"] == 2500
    r = sample_planlift(ck, 6, tmp_path / "s", seed=0, batch=6, progress=False, redraws=3)
    assert r.written >= 5, r.invalid
    assert validate_path(tmp_path / "s") == []
    assert cvp((h.vertices, h.lines) for h in read_dataset(tmp_path / "s" / "v1")) == (100.0, 100.0)


def _oracle_moves(avail, r, c, lo, hi, target, along_row):
    """line_moves by brute force: a breadth-first search per move on the grid without the side just drawn,
    over (pixel, where the path left the target's column): a path going up from a new corner in the target's
    column may not reach the target straight, and once it turns off at row q it may not reuse that column's
    pixels from q down."""
    from collections import deque

    H, W = avail.shape
    tr, tc = target
    STRAIGHT, FREE = H, -1
    out = np.zeros(hi - lo + 1, bool)
    for x in range(lo, hi + 1):
        if x == c:
            continue
        rest = avail.copy()
        rest[r, min(c, x):max(c, x) + 1] = False
        if not rest[tr, tc]:
            continue
        seen, todo = set(), deque()
        for dr in (-1, 1):
            if 0 <= r + dr < H and rest[r + dr, x]:
                todo.append((r + dr, x, STRAIGHT if along_row and dr == -1 and x == tc else FREE))
        while todo:
            state = todo.popleft()
            y, z, q = state
            if state in seen:
                continue
            seen.add(state)
            if (y, z) == (tr, tc):
                if q != STRAIGHT:
                    out[x - lo] = True
                    break
                continue
            for dy, dz in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                ny, nz = y + dy, z + dz
                if not (0 <= ny < H and 0 <= nz < W and rest[ny, nz]):
                    continue
                nq = q
                if q == STRAIGHT and dy != -1:
                    nq = y  # turned off the column at row y
                if 0 <= nq < H and nz == tc and nq <= ny < r:
                    continue  # the side up the column holds these pixels
                todo.append((ny, nz, nq))
    return out


def test_line_moves_match_a_brute_force_search():
    """On random small grids, pens and targets, the moves line_moves keeps are exactly those from which a
    path of free pixels (not straight up from a corner in the target's column) reaches the target."""
    from housewire_model.planlift.grammar import _run, line_moves

    # a bridge: the pen's way east of (2, 4) leads back west to the target only through a part of the grid
    # that joins the row's stretch beyond the new corner to the stretch behind the pen
    avail = np.array([[1, 0, 1, 1, 1, 1, 1],
                      [1, 0, 1, 0, 0, 1, 1],
                      [1, 1, 1, 0, 1, 1, 1],
                      [1, 1, 1, 0, 1, 1, 1],
                      [1, 1, 1, 0, 1, 1, 1]], bool)
    got = line_moves(avail, 2, 3, 0, 6, (0, 0), False)
    assert got[4] and (got == _oracle_moves(avail, 2, 3, 0, 6, (0, 0), False)).all()
    rng = np.random.default_rng(0)
    checked = kept = 0
    for _ in range(400):
        H, W = rng.integers(4, 9, 2)
        avail = rng.random((H, W)) < rng.uniform(0.55, 0.9)
        r, c = int(rng.integers(H)), int(rng.integers(W))
        avail[r, c] = False
        lo, hi = _run(avail[r], c)
        if lo == hi:
            continue
        free = np.argwhere(avail)
        tr, tc = (int(v) for v in free[rng.integers(len(free))])
        along = bool(rng.integers(2))
        got = line_moves(avail, r, c, lo, hi, (tr, tc), along)
        want = _oracle_moves(avail, r, c, lo, hi, (tr, tc), along)
        assert (got == want).all(), (avail.astype(int), r, c, lo, hi, (tr, tc), along, got, want)
        checked += 1
        kept += int(got.sum())
    assert checked > 300 and 0 < kept < checked * 4  # both answers occur


def _assert_the_grammar_allows(houses) -> int:
    """Every token of each house's plan sequence, in the grid's 8 symmetries, is allowed where it comes;
    returns the sequences checked."""
    from housewire_model.planlift.grammar import PlanGrammar
    from housewire_model.planlift.outlines import house_outlines, transform_plan
    from housewire_model.planlift.tokens import plan_tokens

    n = 0
    for house in houses:
        plan = house_outlines(house)
        for k in range(8):
            try:
                seq = plan_tokens(transform_plan(plan, k))
            except GeometryError:
                continue
            g = PlanGrammar()
            for i, t in enumerate(seq):
                assert g.allowed()[t], (house.source, k, i)
                g.push(int(t))
            assert g.done and not g.cut
            n += 1
    return n


def test_grammar_allows_every_built_plan_in_every_symmetry(tiny_dataset):
    """The look-ahead (dead ends, corner and segment limits, the margin) refuses no plan the data holds."""
    houses = list(read_dataset(tiny_dataset))[:8]
    assert _assert_the_grammar_allows(houses) >= 8 * len(houses) - 8


def test_grammar_allows_every_real_plan_in_every_symmetry(real_plans_dir):
    from housewire_data.build.house import build_house
    from housewire_data.plans.rplan import read_plan

    houses = [build_house(read_plan(p))[0] for p in sorted(real_plans_dir.glob("*.png"))]
    assert _assert_the_grammar_allows(houses) >= 8 * len(houses) - 8


def test_random_walks_never_reach_a_dead_end():
    """Walks drawing uniformly among the allowed tokens, with no length limits, are never left with no way
    on, except where the only way to close a room would enclose fewer than its 16 pixels (the one rule the
    look-ahead does not see; a ring round an earlier room it sees: housewire_model.planlift.enclosure)."""
    from housewire_model.planlift.grammar import PlanGrammar, _pixels, fill_ring
    from housewire_model.planlift.tokens import END

    rng = np.random.default_rng(3)
    whole = stuck = 0
    for _ in range(25):
        g = PlanGrammar(max_tokens=10**6, max_rooms=4, max_corners=10**6)
        while not g.done:
            ok = g.allowed()
            if np.flatnonzero(ok).tolist() == [END] and not g._closable():
                # stuck: only ever while a room is open, at a corner whose closing ring is too small
                assert g.rooms > 0 and g.j >= 4 and g.j % 2 == 0, (g.j, g.tokens)
                ring = g.corners + [(g.c0, g.r)]
                assert _pixels(ring) < 16 and not (fill_ring(np.asarray(ring)) & ~g.free).any(), g.tokens
                stuck += 1
            g.push(int(rng.choice(np.flatnonzero(ok))))
        whole += not g.cut
    assert whole >= 15 and whole + stuck == 25


def test_footprint_is_obeyed_by_construction(tiny_dataset, planlift_run, tmp_path):
    """The exterior closes only in the asked footprint bucket: a built plan replays whole with its own
    bucket and its exterior cannot close with another; the samples of a footprint condition all have it."""
    from housewire_data.condition import Condition, check_condition
    from housewire_data.condition.check import measured_footprint
    from housewire_data.condition.vocabulary import FOOTPRINT_BUCKETS
    from housewire_model.planlift.grammar import PlanGrammar
    from housewire_model.planlift.outlines import house_outlines
    from housewire_model.planlift.samples import sample_planlift
    from housewire_model.planlift.tokens import TYPE_BASE, plan_tokens

    seen = set()
    for house in list(read_dataset(tiny_dataset))[:6]:
        seq = plan_tokens(house_outlines(house))
        own = measured_footprint(house)
        seen.add(own)
        for bucket in FOOTPRINT_BUCKETS:
            g = PlanGrammar(footprint=bucket)
            for t in seq[:len(house_outlines(house).exterior)]:
                g.push(int(t))
            assert g.allowed()[TYPE_BASE:].any() == (bucket == own)
    assert len(seen) >= 2
    with pytest.raises(ValueError, match="footprint 'huge'"):
        PlanGrammar(footprint="huge")
    for bucket in ("small", "large"):
        c = Condition(footprint=bucket)
        r = sample_planlift(planlift_run, 4, tmp_path / bucket, temperature=1.0, seed=0, batch=4, progress=False,
                            conditions=[c])
        houses = list(read_dataset(tmp_path / bucket / "v1"))
        # a model memorizing three plans is pushed off them; what it closes has the footprint
        assert len(houses) == r.written >= 1
        assert all(check_condition(h, c)["footprint"] for h in houses)


def test_tokens_to_close_by_hand_and_walks_close_within_their_corners():
    """The tokens an outline still needs, on a hand-made grid; and random walks with a 16-corner limit
    mostly close within it (without the budget rule most run out)."""
    from housewire_model.planlift.grammar import PlanGrammar, tokens_to_close

    avail = np.ones((8, 8), bool)
    avail[0, 0] = False  # the first corner, drawn
    across, down = tokens_to_close(avail, 0, 0, 6)
    assert across[3, 5] == 0 and down[3, 5] == 1 and across[3, 0] == 2  # in column c0 itself: not a corner
    avail[2, 0] = False  # column 0 blocked below row 1: only row 1 closes
    across, down = tokens_to_close(avail, 0, 0, 6)
    assert across[1, 5] == 0 and across[3, 5] == 2 and down[3, 5] == 1
    avail[1:7, 5] = False  # column 5 blocked too: from (7, 5) up column 5 no longer reaches row 1
    across, down = tokens_to_close(avail, 0, 0, 6)
    assert down[7, 5] == 3 and across[7, 5] == 2
    assert tokens_to_close(avail, 0, 0, 1)[0][7, 5] == 2  # beyond the depth: depth + 1

    rng = np.random.default_rng(0)
    whole = 0
    for _ in range(12):
        g = PlanGrammar(max_tokens=10**6, max_rooms=1, max_corners=16)
        while not g.done:
            g.push(int(rng.choice(np.flatnonzero(g.allowed()))))
        whole += not g.cut
    assert whole >= 10


def test_plans_stay_under_the_segment_limit():
    """Random walks under a 160-segment limit close plans whose houses, raised with each roof style, have
    fewer than 160 segments; the rooms end where no 4-corner room would fit."""
    from housewire_model.planlift.grammar import PlanGrammar
    from housewire_model.planlift.tokens import END, tokens_plan

    rng = np.random.default_rng(5)
    raised_n = 0
    for _ in range(10):
        g = PlanGrammar(max_tokens=10**6, max_rooms=24, max_corners=64, max_segments=160)
        while not g.done:
            ok = g.allowed()
            if g.j == 0 and g.rooms > 0:
                assert g.corner_limit() >= 4
            g.push(int(rng.choice(np.flatnonzero(ok))))
        if g.cut:
            continue
        ext, rooms = tokens_plan(np.asarray(g.tokens)).as_builder_input()
        for roof in ("hip", "gable", "mansard"):
            house = raise_outlines(ext, rooms, 0, BuildParams(roof=roof, max_segments=10**6))
            assert len(house.lines) < 160, (roof, len(house.lines), g.tokens)
            raised_n += 1
        assert g.tokens[-1] == END
    assert raised_n >= 18


def test_segments_are_kept_for_the_asked_rooms():
    """A room program keeps segments for its rooms: the exterior's corner limit leaves 12 segments (a 4-corner
    room) per asked room, and a room's limit 12 per asked room still missing after it; so in random walks
    under a 180-segment limit with three asked rooms, every room begins with segments left for itself and
    every asked room still missing (a room of another type is drawn only where they fit)."""
    from housewire_model.planlift.grammar import PlanGrammar
    from housewire_model.planlift.tokens import TYPE_BASE

    assert PlanGrammar().corner_limit() == 55  # (400 - 1 - 12) // 7
    assert PlanGrammar({"bathroom": 2, "bedroom": 3}).corner_limit() == 48  # (399 - 60) // 7
    g = PlanGrammar({"bathroom": 2, "bedroom": 3})
    for t in (100, 100, 120, 120):  # a 4-corner exterior: 28 segments
        g.push(t)
    g.push(TYPE_BASE + 3)  # the first room a bathroom: four asked rooms still missing after it
    assert g.corner_limit() == min(64, (399 - 28 - 48) // 3)
    rng = np.random.default_rng(6)
    starts = tight = 0
    for _ in range(8):
        g = PlanGrammar({"bathroom": 1, "kitchen": 1, "balcony": 1}, max_tokens=10**6, max_segments=180)
        while not g.done:
            if g.j == 0 and g.rooms > 0:
                left = 180 - 1 - g._segments(0)
                assert left >= 12 * (g._missing() + 1), (left, g._missing(), g.tokens)
                starts += 1
                tight += left < 12 * (g._missing() + 2)
            ok = np.flatnonzero(g.allowed())
            marks = ok[ok >= TYPE_BASE]
            g.push(int(rng.choice(marks if len(marks) and rng.random() < 0.7 else ok)))
    assert starts >= 30 and tight >= 3
