"""Room-type tokens and the conditional transformer: markers round-trip and
decode to typed rooms; the step API equals the training forward with a
condition; guidance 0 is the unconditional path; the cache changes nothing;
a tiny conditional model trained on 16 houses of distinct room programs
gives, at temperature 0.1, the program it is asked for."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from housewire_data.condition import Condition, check_condition, house_condition
from housewire_data.format.dataset import read_dataset
from housewire_model.conditioning import ConditionVocab, default_vocab, drop_condition, house_values
from housewire_model.config import preset
from housewire_model.decode import segments_to_house
from housewire_model.roomtokens import insert_markers, room_starts, split_markers
from housewire_model.sampling import sample_tokens
from housewire_model.transformer import TOKENS_PER_SEGMENT, build_transformer

from tests.helpers import assert_steps_follow_the_teacher

K = 64


def _model(fine_context: int = 3, remaining: bool = False):
    cfg = preset("small").transformer
    cfg.fine_context, cfg.conditional, cfg.room_tokens, cfg.remaining_counts = fine_context, True, True, remaining
    torch.manual_seed(0)
    m = build_transformer(cfg, K, default_vocab().sizes, default_vocab().room_codes()).eval()
    torch.manual_seed(1)  # the same draws below whatever the constructor drew
    with torch.no_grad():
        m.fine_position.normal_()
        m.to_logits.bias[m.marker_base:] += 2.0  # markers likely enough to be drawn
        if remaining:
            m.left.weight.normal_()  # zero at the start of training: here, make them matter
            m.left_fine.weight.normal_()
    return m


def _condition(n: int = 2) -> torch.Tensor:
    v = default_vocab()
    rows = [Condition({"bedroom": 3, "bathroom": 2}, roof="gable"), Condition({"kitchen": 1}, footprint="large")]
    return torch.from_numpy(np.stack([v.encode(rows[i % 2]) for i in range(n)]))


def test_markers_round_trip_and_decode_to_typed_rooms(tiny_dataset):
    hs = read_dataset(tiny_dataset, "train")
    h = hs[0]
    starts = room_starts(h)
    rooms = np.flatnonzero(h.room_type >= 0)
    assert np.count_nonzero(starts >= 0) == len(rooms) > 0
    L = len(h.lines)
    tokens = torch.arange(L * 4).reshape(1, L, 4) % K
    seq, mask = insert_markers(tokens, torch.ones(1, L, dtype=torch.bool), torch.from_numpy(starts)[None], K + 1)
    assert seq.shape == (1, L + len(rooms), 4) and bool(mask.all())
    codes, types, sections = split_markers(seq[0].numpy(), K + 1)
    assert np.array_equal(codes, tokens[0].numpy())
    assert np.array_equal(sections[starts >= 0], np.arange(len(rooms)))
    # every segment of a room component carries its room's type; the exterior comes before any marker
    expect = np.where(h.semantic == 1, h.room_type[h.component], -2)
    assert np.array_equal(types[h.semantic != 2], expect[h.semantic != 2])
    coords = h.vertices[h.lines].reshape(-1, 6)
    d = segments_to_house(coords, "semantic", types, sections)
    assert d.problem is None
    assert np.array_equal(d.house.room_type, h.room_type)
    assert house_condition(d.house).rooms == house_condition(h).rooms
    # one marker, one room: with the second room's marker gone, the second room is of unknown type
    second = sections == 1
    merged_types, merged_sections = types.copy(), sections.copy()
    merged_types[second], merged_sections[second] = types[sections == 0][0], 0
    d = segments_to_house(coords, "semantic", merged_types, merged_sections)
    assert d.house.room_type[2] == -1
    assert np.array_equal(np.delete(d.house.room_type, 2), np.delete(h.room_type, 2))


def test_insert_markers_pads_rows_of_different_lengths():
    tokens = torch.arange(2 * 3 * 4).reshape(2, 3, 4)
    mask = torch.tensor([[True, True, True], [True, False, False]])
    starts = torch.tensor([[-1, 4, 0], [2, -1, -1]])
    seq, m = insert_markers(tokens, mask, starts, 100)
    assert m.tolist() == [[True] * 5, [True, True, False, False, False]]
    assert seq[0, :, 0].tolist() == [0, 104, 4, 100, 8]
    assert seq[1, :, 0].tolist() == [102, 12, 0, 0, 0]
    assert (seq[0, 1] == 104).all()


@pytest.mark.parametrize("cache,remaining", [(True, False), (False, False), (True, True), (False, True)])
def test_conditional_step_logits_equal_the_training_forward(cache, remaining):
    m = _model(remaining=remaining)
    tokens = torch.randint(0, K, (2, 5, TOKENS_PER_SEGMENT), generator=torch.Generator().manual_seed(1))
    tokens[0, 1], tokens[1, 3], tokens[0, 3] = m.marker_base + 1, m.marker_base + 3, m.marker_base + 7  # rooms
    cond = _condition()
    seen = {}
    hook = m.to_logits.register_forward_hook(lambda mod, i, o: seen.setdefault("x", o))
    with torch.no_grad():
        m(tokens, torch.ones(2, 5, dtype=torch.bool), cond)
        hook.remove()
        teacher = seen["x"].reshape(2, 6, TOKENS_PER_SEGMENT, -1).reshape(2, 24, -1)[:, :21]
        assert_steps_follow_the_teacher(m, m.init_state(2, "cpu", cond), teacher, tokens.reshape(2, -1), cache,
                                        TOKENS_PER_SEGMENT)
    # the condition matters: another one gives other logits
    with torch.no_grad():
        other = m.next_logits(m.init_state(2, "cpu", cond.flip(0)), cache=cache)
        first = m.next_logits(m.init_state(2, "cpu", cond), cache=cache)
    assert not torch.allclose(other, first)


def _sample(m, guidance, cache=True, condition=None, seed=7):
    g = torch.Generator().manual_seed(seed)
    return sample_tokens(m, 2, g, temperature=1.0, top_k=20, max_segments=24, min_segments=12, cache=cache,
                         condition=condition, guidance=guidance)


def test_guidance_zero_is_the_unconditional_path():
    m = _model()
    cond = _condition()
    unconditional = _sample(m, 1.0, condition=None)
    assert all(np.array_equal(a, b) for a, b in zip(_sample(m, 0.0, condition=cond), unconditional))
    # ... and the condition does change what guidance 1 draws
    assert not all(np.array_equal(a, b) for a, b in zip(_sample(m, 1.0, condition=cond), unconditional))


def test_rooms_left_counts_each_classs_markers_down_from_the_asked_number():
    m = _model(remaining=True)
    v = default_vocab()
    bed, bath, kitchen = (v.room_classes.index(c) for c in ("bedroom", "bathroom", "kitchen"))
    master, second, bathroom = 1, 7, 3  # RPLAN codes (two kinds of bedroom)
    cond = torch.from_numpy(np.stack([v.encode(Condition({"bedroom": 2, "bathroom": 0})), v.encode(Condition({}))]))
    code = lambda c: m.marker_base + c  # noqa: E731
    first = torch.tensor([[5, code(master), 9, code(bathroom), code(second), 3, code(master)]] * 2)
    left = m.rooms_left(first, cond)
    assert left.shape == (2, 7, len(v.room_classes))
    # 2 bedrooms asked: 2 left (value 4) until the master room, 1 until the second room, then 0, then over
    assert left[0, :, bed].tolist() == [4, 3, 3, 3, 2, 2, 1]
    assert left[0, :, bath].tolist() == [2, 2, 2, 1, 1, 1, 1]  # 0 bathrooms asked: over from the first
    assert (left[0, :, kitchen] == 0).all() and (left[1] == 0).all()  # free slots stay free
    # the class of master rooms alone is free here, whatever bedrooms count
    assert (left[0, :, v.room_classes.index("master room")] == 0).all()


def test_a_zero_remaining_embedding_is_the_model_without_it():
    with_, without = _model(remaining=True), _model(remaining=False)
    with torch.no_grad():
        with_.left.weight.zero_()
        with_.left_fine.weight.zero_()
    tokens = torch.randint(0, K, (2, 5, TOKENS_PER_SEGMENT), generator=torch.Generator().manual_seed(1))
    tokens[0, 1] = with_.marker_base + 1
    mask = torch.ones(2, 5, dtype=torch.bool)
    with torch.no_grad():
        assert torch.equal(with_(tokens, mask, _condition()).loss, without(tokens, mask, _condition()).loss)


def test_remaining_counts_needs_a_conditional_model_with_room_tokens():
    cfg = preset("small").transformer
    cfg.room_tokens, cfg.remaining_counts = True, True
    with pytest.raises(ValueError, match="remaining_counts"):
        build_transformer(cfg, K, (), ())


@pytest.mark.parametrize("guidance,remaining", [(1.0, False), (3.0, False), (1.0, True), (3.0, True)])
def test_conditional_sampling_with_and_without_the_cache_gives_identical_tokens(guidance, remaining):
    m = _model(remaining=remaining)
    cond = _condition()
    a, b = _sample(m, guidance, True, cond), _sample(m, guidance, False, cond)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    markers = np.concatenate(a)[:, 0] >= m.marker_base
    assert markers.any()  # the test exercises markers: four copies each, never inside a segment
    rows = np.concatenate(a)
    assert (rows[markers] == rows[markers][:, :1]).all()
    assert (rows[~markers] < m.end).all()


def test_condition_dropout_frees_whole_conditions_attributes_and_classes():
    v = default_vocab()
    values = torch.from_numpy(np.tile(v.encode(Condition({c: 1 for c in v.room_classes}, "hip", "small")), (4000, 1)))
    torch.manual_seed(0)
    out = drop_condition(values, v, 0.1, 0.2)
    R = len(v.room_classes)
    assert ((out == 0) | (out == values)).all()
    whole = (out == 0).all(1).float().mean().item()
    assert 0.08 < whole < 0.13  # 0.1 whole, plus rooms, roof and footprint dropped together (0.9 * 0.2^3 ~ 0.007)
    roof_free = (out[:, R] == 0).float().mean().item()
    assert abs(roof_free - (0.1 + 0.9 * 0.2)) < 0.03
    some = ((out[:, :R] == 0).any(1) & (out[:, :R] != 0).any(1)).float().mean().item()
    assert some > 0.3  # thinning: partial room programs, as a user writes them
    assert ConditionVocab.from_dict(v.to_dict()) == v


# ---------------------------------------------------------------- a trained conditional model


@pytest.fixture(scope="session")
def distinct_programs(tiny_dataset, tmp_path_factory):
    """tiny_dataset's 16 train houses (which the session's autoencoder
    memorizes), of 16 distinct room programs: where a house repeats an
    earlier program, its last room is relabelled (study, balcony, entrance,
    storage, dining room: the first that makes the program new)."""
    import dataclasses

    from housewire_data.format.dataset import write_dataset
    from housewire_data.format.house import HouseSet

    hs = read_dataset(tiny_dataset, "train")
    seen, houses = set(), []
    for i in range(len(hs)):
        h = hs[i]
        key = tuple(house_condition(h).rooms.items())
        for t in (6, 9, 10, 11, 4):
            if key not in seen:
                break
            rt = h.room_type.copy()
            rt[np.flatnonzero(rt >= 0)[-1]] = t
            h = dataclasses.replace(hs[i], room_type=rt)
            key = tuple(house_condition(h).rooms.items())
        assert key not in seen
        seen.add(key)
        houses.append(h)
    out = tmp_path_factory.mktemp("programs") / "dataset"
    write_dataset(out, {"train": HouseSet.from_houses(houses, "semantic")})
    return out


@pytest.fixture(scope="session")
def conditional_run(memorizing_autoencoder, distinct_programs, tmp_path_factory):
    """A conditional transformer of 150 steps on the session's memorizing autoencoder (tests/model/conftest.py).
    150 is where the asked programs come back as at 250 (15 of 16 at sampling seeds 0 to 3 for each of 150, 175
    and 250 steps); at 125 it is 9 to 12 of 16, at 100 none (docs/testing.md)."""
    from housewire_model.train import train_transformer
    from tests.helpers import overfit_config

    cfg = overfit_config(250, 150)
    cfg.transformer.conditional = cfg.transformer.room_tokens = cfg.transformer.remaining_counts = True  # --conditional
    out = tmp_path_factory.mktemp("condrun") / "run"
    train_transformer(distinct_programs, out, cfg, memorizing_autoencoder / "last.pt", device="cpu",
                      progress=False)
    return out


def test_a_conditional_model_gives_the_program_it_is_asked_for(conditional_run, distinct_programs):
    from housewire_model.checkpoint import build_models, load_checkpoint
    from housewire_model.generate import decode_sequences

    ck = load_checkpoint(conditional_run / "transformer" / "last.pt")
    vocab = ConditionVocab.from_dict(ck["condition_vocab"])
    _, ae, tf = build_models(ck)
    hs = read_dataset(distinct_programs, "train")
    conditions = [house_condition(hs[i]) for i in range(len(hs))]
    assert len({tuple(c.rooms.items()) for c in conditions}) == 16
    values = torch.from_numpy(house_values(hs, vocab))
    seqs = sample_tokens(tf, 16, torch.Generator().manual_seed(0), temperature=0.1, top_k=None, condition=values)
    decoded = decode_sequences(ae, seqs, marker_base=tf.marker_base)
    ok = [d.house is not None and check_condition(d.house, Condition(c.rooms))["rooms"]
          for d, c in zip(decoded, conditions)]
    assert sum(ok) >= 0.9 * 16, ok


def test_a_prefix_for_a_room_token_model_carries_the_markers_of_training(distinct_programs):
    from housewire_data.format.order import apply_order
    from housewire_model.autoencoder import SegmentAutoencoder, segment_tokens
    from housewire_model.data import collate
    from housewire_model.generate import prefix_tokens

    torch.manual_seed(0)
    ae = SegmentAutoencoder(preset("tiny").autoencoder).eval()  # any encoder: the layout is what is tested
    marker_base = ae.codebook_size + 1  # as the transformer's
    house = apply_order(read_dataset(distinct_programs, "train")[3], "semantic")
    starts = room_starts(house)
    n_ext = int(np.count_nonzero(house.component == house.component[0]))
    assert np.count_nonzero(starts >= 0) >= 2
    with torch.no_grad():
        _, idx, _ = ae.encode(collate([house], ae.cfg.n_bins))
    tokens = segment_tokens(idx)
    full, _ = insert_markers(tokens, torch.ones(tokens.shape[:2], dtype=torch.bool),
                             torch.from_numpy(starts)[None], marker_base)
    second_room = int(np.flatnonzero(starts >= 0)[1])
    for keep, markers in (("exterior", 0), (str(n_ext + 1), 1), (str(second_room + 1), 2)):
        pre = prefix_tokens(ae, house, keep, marker_base=marker_base)
        assert np.count_nonzero(pre[:, 0] >= marker_base) == markers
        np.testing.assert_array_equal(pre, full[0, : len(pre)].numpy())  # the training sequence's start
    plain = prefix_tokens(ae, house, str(second_room + 1))
    np.testing.assert_array_equal(plain, tokens[0, : second_room + 1].numpy())  # no markers without marker_base


def test_the_heldout_loss_reads_a_conditional_checkpoint_with_each_houses_condition(conditional_run,
                                                                                    distinct_programs):
    from housewire_model.heldout import heldout_loss

    ck = conditional_run / "transformer" / "last.pt"
    r = heldout_loss(ck, distinct_programs, "train")
    assert r.houses == 16 and r.accuracy > 0.8  # its own 16 houses, markers and conditions as in training
    free = heldout_loss(ck, distinct_programs, "train", free=True)
    assert free.houses == 16 and r.loss < free.loss  # the condition (16 distinct programs) tells it something


def test_rejection_sampling_keeps_drawing_until_a_house_obeys_and_the_bench_agrees(conditional_run, distinct_programs,
                                                                                    tmp_path):
    import json

    from housewire_bench.conditions import condition_report
    from housewire_model.generate import sample_houses

    hs = read_dataset(distinct_programs, "train")
    conditions = [Condition(house_condition(hs[i]).rooms) for i in range(4)]
    longest = max(len(hs[i].lines) for i in range(len(hs))) + 16  # room markers count as segments
    # at 0.3 (rooms asked, roof and footprint free) some houses obey at once, some after a miss, some never in 6
    # draws: each path of the rejection is taken (at 1.5 none obeyed: every house was drawn 6 times for nothing)
    kw = dict(conditions=conditions, temperature=0.3, batch=4, seed=3, progress=False, device="cpu",
              max_segments=longest)  # a draw that never ends costs at most this
    once = sample_houses(conditional_run, 4, tmp_path / "once", **kw)
    assert once.rejection is None
    r = sample_houses(conditional_run, 4, tmp_path / "again", tries=6, **kw)
    j = r.rejection
    per = j["per_house"]
    assert j["tries"] == 6 and j["draws"] == sum(h["draws"] for h in per) and 0 <= j["obeyed"] <= j["draws"]
    assert j["draws"] > 4  # some house was drawn again
    assert j["first_obeyed"] == sum(h["first"] == "obeys" for h in per)
    assert all(h["first"] in ("obeys", "misses", "invalid") and (h["first"] != "obeys" or h["draws"] == 1)
               for h in per)
    assert all(1 <= h["draws"] <= 6 and (h["obeys"] or h["draws"] == 6) for h in per)
    # a house that obeys stopped at the draw that obeyed: one obeying draw per obeying house
    assert j["obeyed"] == sum(h["obeys"] for h in per)
    assert j["obeyed"] > j["first_obeyed"]  # a house that missed at first obeyed on a later draw
    first = condition_report(tmp_path / "once")
    kept = condition_report(tmp_path / "again")
    assert kept.accuracy["rooms"] > first.accuracy["rooms"]
    # what the manifest says obeys is what hwire bench --conditions measures on the written houses
    written = json.loads((tmp_path / "again" / "manifest.json").read_text())["files"]
    obeys = [per[int(f[:5])]["obeys"] for f in written]
    assert [h["all"] for h in kept.checks] == obeys
    # the same seed gives the same houses and the same record
    sample_houses(conditional_run, 4, tmp_path / "third", tries=6, **kw)
    third = json.loads((tmp_path / "third" / "manifest.json").read_text())
    again = json.loads((tmp_path / "again" / "manifest.json").read_text())
    assert [third[k] for k in ("files", "invalid", "rejection")] == [again[k] for k in ("files", "invalid", "rejection")]
    for f in written:
        assert (tmp_path / "third" / f).read_bytes() == (tmp_path / "again" / f).read_bytes()


def test_tries_need_a_condition(conditional_run, tmp_path):
    from housewire_data.format.errors import UsageError
    from housewire_model.generate import sample_houses

    with pytest.raises(UsageError, match="--tries"):
        sample_houses(conditional_run, 2, tmp_path / "s", tries=3, progress=False, device="cpu")


def _marker_counts(seqs, m, classes) -> np.ndarray:
    """Per sequence, the markers of each room slot: (B, R)."""
    out = []
    for s in seqs:
        t = s[:, 0][s[:, 0] >= m.marker_base] - m.marker_base
        out.append(classes[t].sum(0))
    return np.stack(out)


@pytest.mark.parametrize("cache", [True, False])
def test_cap_rooms_never_starts_a_room_beyond_the_asked_count(cache):
    from housewire_model.conditioning import asked_rooms, marker_classes

    m = _model()
    v = default_vocab()
    with torch.no_grad():  # bedrooms (a master room) and bathrooms likely
        m.to_logits.bias[m.marker_base + 1] += 3.0
        m.to_logits.bias[m.marker_base + 3] += 3.0
    cond = torch.from_numpy(np.stack([v.encode(Condition({"bedroom": 1, "bathroom": 0}))] * 4))
    classes = marker_classes(v.room_codes(), m.markers)
    asked = asked_rooms(cond.numpy(), v)
    g = lambda: torch.Generator().manual_seed(3)  # noqa: E731
    kw = dict(temperature=1.0, top_k=None, max_segments=40, min_segments=30, cache=cache, condition=cond)
    free_seqs = sample_tokens(m, 4, g(), **kw)
    free = _marker_counts(free_seqs, m, classes)
    capped_seqs = sample_tokens(m, 4, g(), **kw, cap_rooms=(torch.from_numpy(asked), torch.from_numpy(classes)))
    capped = _marker_counts(capped_seqs, m, classes)
    bed, bath = v.room_classes.index("bedroom"), v.room_classes.index("bathroom")
    assert (free[:, bed] > 1).any() and (free[:, bath] > 0).any()  # the model alone writes too many
    assert (capped[:, bed] <= 1).all() and (capped[:, bath] == 0).all()
    assert capped.sum() > 0  # other rooms are still started (free classes are not capped)
    # the same draws until a capped marker would have been drawn
    assert np.array_equal(capped_seqs[0][:1], free_seqs[0][:1])


def test_cap_rooms_needs_a_condition(conditional_run, tmp_path):
    from housewire_data.format.errors import UsageError
    from housewire_model.generate import sample_houses

    with pytest.raises(UsageError, match="--cap-rooms"):
        sample_houses(conditional_run, 2, tmp_path / "s", cap_rooms=True, progress=False, device="cpu")


def test_capped_samples_never_have_more_rooms_of_an_asked_class_and_say_so(conditional_run, distinct_programs,
                                                                           tmp_path):
    import json

    from housewire_model.generate import sample_houses

    hs = read_dataset(distinct_programs, "train")
    longest = max(len(hs[i].lines) for i in range(len(hs))) + 16
    asked = {"bedroom": 1, "bathroom": 0}
    kw = dict(conditions=[Condition(asked)], temperature=1.5, batch=4, seed=3, progress=False, device="cpu",
              max_segments=longest)
    sample_houses(conditional_run, 8, tmp_path / "free", **kw)
    sample_houses(conditional_run, 8, tmp_path / "capped", cap_rooms=True, **kw)
    manifest = json.loads((tmp_path / "capped" / "manifest.json").read_text())
    assert manifest["cap_rooms"] is True
    assert "cap_rooms" not in json.loads((tmp_path / "free" / "manifest.json").read_text())

    def over(folder) -> list[bool]:
        from housewire_data.format.open import open_houses

        got = open_houses(folder)
        rooms = [house_condition(got[i]).rooms for i in range(len(got))]
        return [any(r.get(c, 0) > n for c, n in asked.items()) for r in rooms]

    assert not any(over(tmp_path / "capped"))
    assert any(over(tmp_path / "free"))  # the 16 programs have bathrooms: the model alone writes them
