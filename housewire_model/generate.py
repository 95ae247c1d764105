"""Sampling houses: from a final-stage checkpoint (a transformer's, 3dwire or
meshgpt; a segment model's, polygen) or a run directory to a samples folder, written in the
published layout (``OUT/00000.npz`` ...) and as a format v1 dataset
(``OUT/v1/``, split ``samples``), with ``OUT/manifest.json`` naming the
checkpoint, its config, the seed and the training dataset (so that ``hwire
bench OUT`` finds its reference).

A sequence that decodes to no valid house is reported in the manifest's
``invalid`` list with the reason and never written.

A conditional checkpoint samples each house for a condition (one for all, or
one per sample) with classifier-free guidance; the manifest's
``conditions`` holds each written house's condition, in file order, and an
invalid sequence's entry its condition.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from housewire_data.format.dataset import write_dataset
from housewire_data.format.errors import UsageError
from housewire_data.format.house import House, HouseSet
from housewire_data.format.open import open_houses
from housewire_data.format.order import apply_order
from housewire_data.format.published import write_official_file
from housewire_data.format.samples import SAMPLES_SPLIT, SamplesManifest, is_samples_folder, write_samples_manifest

from .checkpoint import build_models, build_polygen, load_checkpoint
from .decode import Decoded, segments_to_house
from .features import dequantize

__all__ = ["SampleReport", "unify_by_code", "decode_sequences", "prefix_tokens", "resolve_checkpoint", "sample_houses"]


@dataclass
class SampleReport:
    out: Path
    written: int
    invalid: list[dict[str, Any]] = field(default_factory=list)
    seconds: float = 0.0
    rejection: dict[str, Any] | None = None  # with tries > 1: the manifest's "rejection"
    inside: dict[str, Any] | None = None  # with inside > 0: the manifest's "inside"


def unify_by_code(tokens: np.ndarray, bins: np.ndarray) -> np.ndarray:
    """Give every endpoint with the same vertex code the same bins.

    The autoencoder quantizes per vertex, so endpoints that carry the same
    code pair are one vertex; the decoder, reading each segment in its own
    context, may still decode them a bin apart. Each coordinate of a code's
    endpoints takes the most frequent decoded bin (the lowest on ties).

    Parameters
    ----------
    tokens : (S, 2Q) int
    bins : (S, 6) int

    Returns
    -------
    (S, 6) int64
    """
    S = len(tokens)
    codes = np.asarray(tokens, np.int64).reshape(S * 2, -1)
    b = np.asarray(bins, np.int64).reshape(S * 2, 3).copy()
    _, group = np.unique(codes, axis=0, return_inverse=True)
    group = group.reshape(-1)
    for axis in range(3):
        # per (group, bin) counts; the mode per group
        pairs, counts = np.unique(np.stack([group, b[:, axis]], 1), axis=0, return_counts=True)
        order = np.lexsort((pairs[:, 1], -counts, pairs[:, 0]))
        first = order[np.r_[True, pairs[order][1:, 0] != pairs[order][:-1, 0]]]
        mode = np.empty(group.max() + 1, np.int64)
        mode[pairs[first, 0]] = pairs[first, 1]
        b[:, axis] = mode[group]
    return b.reshape(S, 6)


def decode_sequences(ae, sequences: list[np.ndarray], order: str = "semantic", device="cpu",
                     merge: str = "code", marker_base: int | None = None) -> list[Decoded]:
    """Token sequences (S_i, 4) to houses, through the autoencoder's decoder.

    ``merge="code"`` first gives endpoints of the same vertex code the same
    bins (:func:`unify_by_code`); ``"bins"`` merges only endpoints decoded to
    identical bins. ``marker_base``: the sequences carry room-type markers
    from this token on (:mod:`~housewire_model.roomtokens`); the rooms get
    their types.
    """
    import torch

    from .roomtokens import split_markers

    out = []
    for seq in sequences:
        types = sections = None
        if marker_base is not None:
            seq, types, sections = split_markers(seq, marker_base)
        if len(seq) == 0:
            out.append(Decoded(None, "the sequence ended before its first segment"))
            continue
        bins = ae.decode_all(torch.as_tensor(seq, dtype=torch.long, device=device)[None])[0].cpu().numpy()
        if merge == "code":
            bins = unify_by_code(seq, bins)
        out.append(segments_to_house(dequantize(bins, ae.cfg.n_bins), order, types, sections))
    return out


def _read_house(path: Path) -> House:
    if not path.is_file():
        raise UsageError(f"{path}: no such house file")
    hs = open_houses(path)
    if len(hs) != 1:
        raise UsageError(f"{path}: holds {len(hs)} houses; --prefix takes a file of one house")
    return hs[0]


def prefix_tokens(ae, house: House, keep: str, order: str = "semantic", device="cpu",
                  marker_base: int | None = None) -> np.ndarray:
    """The first tokens of a house, to complete.

    Parameters
    ----------
    ae : SegmentAutoencoder
        Encodes the house.
    house : House
    keep : str
        ``"exterior"`` (its exterior component) or a number of segments.
    order : str
        The segment order the model learned.
    device : str
    marker_base : int, optional
        For a transformer with room-type tokens (:mod:`.roomtokens`): each
        kept segment that starts a room is preceded by its room's marker
        segment, as in the sequences the model was trained on.

    Returns
    -------
    (P, 4) int64
        The kept segments' tokens (and markers).
    """
    import torch

    from .autoencoder import segment_tokens
    from .data import collate
    from .roomtokens import insert_markers, room_starts

    house = apply_order(house, order)
    n = len(house.lines)
    if keep == "exterior":
        k = int(np.count_nonzero(house.component == house.component[0])) if n else 0
    else:
        try:
            k = int(keep)
        except ValueError:
            raise UsageError(f"--keep {keep!r}: expected 'exterior' or a number of segments") from None
        if not 0 < k <= n:
            raise UsageError(f"--keep {k}: the prefix house has {n} segments")
    batch = collate([house], ae.cfg.n_bins).to(device)
    with torch.no_grad():
        _, idx, _ = ae.encode(batch)
    tokens = segment_tokens(idx)[:, :k]
    if marker_base is not None:
        starts = torch.as_tensor(room_starts(house)[:k], device=tokens.device)[None]
        tokens, _ = insert_markers(tokens, torch.ones(tokens.shape[:2], dtype=torch.bool, device=tokens.device),
                                   starts, marker_base)
    return tokens[0].cpu().numpy().astype(np.int64)


#: The stage whose checkpoint samples, by the stage before it.
_FINAL = {"autoencoder": "transformer", "vertex": "segment"}


def resolve_checkpoint(path: str | Path) -> Path:
    """A run directory to its final stage's ``last.pt`` (``transformer/`` or
    ``segment/``); any other path as it is."""
    p = Path(path)
    if not p.is_dir():
        return p
    for stage in _FINAL.values():
        if (p / stage / "last.pt").is_file():
            return p / stage / "last.pt"
    raise UsageError(f"{p}: a folder without transformer/last.pt or segment/last.pt; not a trained run directory")


def _sampler(ck: dict[str, Any], device, temperature: float, top_k: int | None, top_p: float | None,
             max_segments: int | None, pre, cache: bool, guidance: float = 1.0, cap_rooms: bool = False,
             inside: tuple[int, float] | None = None):
    """``(model name, order, top_k, extra manifest keys, draw)``: ``draw(b, generator, condition, tick)`` gives
    ``b`` decoded houses and their sequences' segment counts (``condition`` (b, A) or None; ``tick()``, if
    given, is called once a house as each is drawn). With
    ``inside`` ``(tries, tol)`` (the constrained sampler, :mod:`.inside`) each of the ``b`` sequences is drawn
    alone, in turn, from the one generator, and the extra keys' ``"inside"`` is the rule itself (its ``stats``
    grow as it draws)."""
    import torch

    from .sampling import default_top_k, sample_tokens

    order = ck.get("segment_order", "semantic")
    if ck["kind"] == "segment":
        from .polygen.sample import sample_wireframes

        if max_segments is not None:
            raise UsageError("polygen samples whole houses: --max-segments is for 3dwire and meshgpt")
        if top_k is not None:
            raise UsageError("polygen samples with --top-p (nucleus), not --top-k")
        cfg, vm, sm = build_polygen(ck, device)
        top_p = cfg.polygen.top_p if top_p is None else top_p

        def draw_polygen(b, g, condition=None, tick=None):
            rows = sample_wireframes(vm, sm, b, g, temperature, top_p, cache, device)
            for _ in range(b if tick else 0):
                tick()
            return [segments_to_house(c, order) for _, _, c in rows], [len(s) // 2 for _, s, _ in rows]

        return cfg.model, order, None, {"top_p": top_p}, draw_polygen
    if top_p is not None:
        raise UsageError("--top-p is polygen's (nucleus sampling); 3dwire and meshgpt sample with --top-k")
    cfg, ae, tf = build_models(ck, device)
    top_k = default_top_k(tf.vocab) if top_k is None else top_k

    marker_base = tf.marker_base if getattr(tf, "markers", 0) else None
    classes = vocab = None
    if cap_rooms:
        from .conditioning import ConditionVocab, marker_classes

        if marker_base is None or not ck.get("condition_vocab"):
            raise UsageError("--cap-rooms needs a conditional checkpoint with room-type tokens (hwire train --conditional)")
        vocab = ConditionVocab.from_dict(ck["condition_vocab"])
        classes = torch.from_numpy(marker_classes(vocab.room_codes(), tf.markers))

    rule = None
    if inside is not None:
        from .inside import InsideExterior

        if tf.reads_coords:
            raise UsageError("--inside: this transformer reads its decoded coordinates (geometry_input, "
                             "footprint_input), "
                             "which the constrained sampler cannot take back; sample it without --inside")
        rule = InsideExterior(ae.decode_all, tol=inside[1], tries=inside[0], marker_base=marker_base)

    def draw(b, g, condition=None, tick=None):
        cond = None if condition is None else torch.from_numpy(condition).to(device)
        cap = None
        if cap_rooms and condition is not None:
            from .conditioning import asked_rooms

            cap = (torch.from_numpy(asked_rooms(condition, vocab)), classes)
        reader = _readers(tf, ae, marker_base, device)
        if inside is None:
            seqs = sample_tokens(tf, b, g, temperature, top_k, max_segments, prefix=pre, cache=cache, device=device,
                                 condition=cond, guidance=guidance, cap_rooms=cap, geometry=reader)
            for _ in range(b if tick else 0):
                tick()
        else:  # one house at a time: the bar moves with each
            seqs = []
            for i in range(b):
                seqs += sample_tokens(tf, 1, g, temperature, top_k, max_segments, prefix=pre, cache=cache,
                                      device=device, condition=None if cond is None else cond[i:i + 1],
                                      guidance=guidance, cap_rooms=None if cap is None else (cap[0][i:i + 1], cap[1]),
                                      inside=rule)
                if tick:
                    tick()
        return decode_sequences(ae, seqs, order, device, marker_base=marker_base), [len(s) for s in seqs]

    extra = {"guidance": guidance, **({"cap_rooms": True} if cap_rooms else {})} if tf.conditional else {}
    if rule is not None:
        extra["inside"] = rule
    return cfg.model, order, top_k, extra, draw


def _readers(tf, ae, marker_base, device):
    """The coordinate readers a transformer's sampler needs (None: it reads none)."""
    from .footprint import DecodedFootprint
    from .geometry import DecodedGeometry

    readers = []
    if getattr(tf, "geometry", False):
        # a causal decoder's gate reads the whole prefix: decode all of it, and the reader reads the bins the
        # whole sequence decodes to
        window = None if ae.cfg.causal_decoder else 64
        readers.append(DecodedGeometry(ae, tf.cfg.geometry_lag, marker_base, device, window=window))
    if getattr(tf, "footprint", False):
        readers.append(DecodedFootprint(ae.decode_all, marker_base))
    return readers or None


def _conditions(ck: dict[str, Any], conditions, n: int):
    """The conditions per sample as dicts (or None) and encoded (n, A), or (None, None) without any."""
    if conditions is None:
        return None, None
    if not ck.get("condition_vocab"):
        raise UsageError("this checkpoint is not conditional: train one with hwire train --conditional "
                         "(--condition and --guidance need it)")
    from .conditioning import ConditionVocab, encode_conditions

    conditions = list(conditions)
    if len(conditions) not in (1, n):
        raise UsageError(f"{len(conditions)} conditions for {n} samples: give one, or one per sample")
    dicts = [c if c is None or isinstance(c, dict) else c.to_dict() for c in conditions]
    dicts = dicts * n if len(dicts) == 1 else dicts
    try:
        values = encode_conditions(dicts, ConditionVocab.from_dict(ck["condition_vocab"]))
    except ValueError as e:
        raise UsageError(str(e)) from None
    return dicts, values


def _prepare_out(out: Path, overwrite: bool) -> None:
    import shutil

    if out.exists() and not out.is_dir():
        raise UsageError(f"{out}: exists and is not a folder")
    if out.is_dir():
        old = sorted(out.glob("*.npz")) + [p for p in (out / "manifest.json", out / "v1") if p.exists()]
        if old and not overwrite:
            raise UsageError(f"{out}: already holds houses; pass --overwrite to replace its samples, or choose another -o")
        if old:
            if not is_samples_folder(out):
                raise UsageError(f"{out}: not a folder hwire sample wrote; --overwrite only replaces samples")
            for p in old:
                shutil.rmtree(p) if p.is_dir() else p.unlink()
    out.mkdir(parents=True, exist_ok=True)


def sample_houses(
    checkpoint: str | Path,
    n: int,
    out: str | Path,
    temperature: float = 1.0,
    top_k: int | None = None,
    seed: int = 0,
    batch: int = 16,
    device: str | None = None,
    prefix: str | Path | None = None,
    keep: str = "exterior",
    max_segments: int | None = None,
    cache: bool = True,
    progress: bool = True,
    overwrite: bool = False,
    top_p: float | None = None,
    conditions=None,
    guidance: float = 1.0,
    tries: int = 1,
    cap_rooms: bool = False,
    inside: int = 0,
    inside_tol: float = 1.0,
) -> SampleReport:
    """Sample ``n`` houses into ``out`` (see the module docstring).

    ``checkpoint`` is a final-stage checkpoint or a run directory
    (:func:`resolve_checkpoint`). Sequence ``i`` of batch ``k`` is drawn from
    a generator seeded with ``(seed, k)``: the same checkpoint, seed and batch
    size give the same houses. ``top_k`` None keeps 10 % of the vocabulary
    (the paper's filter; 3dwire and meshgpt); ``top_p`` None takes polygen's
    config (nucleus sampling, polygen only). A folder that already holds
    houses is refused unless ``overwrite``, which first removes the earlier
    samples (a samples folder's own files only).

    ``conditions`` (a conditional checkpoint): one
    :class:`~housewire_data.condition.Condition` (or its dict) for every
    sample, or one per sample; ``guidance`` the classifier-free guidance scale
    (1: conditional, 0: unconditional). ``tries`` above 1 draws each house
    again, up to that many times, until it satisfies its condition as
    ``hwire bench --conditions`` checks it (rejection sampling: the houses
    kept are the model's own, given that they obey); a house that never does
    is written from its last valid draw. The manifest's ``rejection`` then
    says, per house, how many draws it took and whether it obeys, and how
    many houses' first draws obeyed (the model's own rate). ``cap_rooms``
    never starts a room of a class that already has the rooms its condition
    asks for (the marker is masked; recorded in the manifest): the model's
    houses, given that no asked class has too many rooms.

    ``inside`` above 0 samples with the constrained sampler of
    :mod:`.inside` (3dwire and meshgpt): a segment whose new vertex lies more
    than ``inside_tol`` bins outside the exterior's decoded box is drawn again,
    up to ``inside`` times. The manifest's ``inside`` records the rule and
    what it did (segments drawn again, given up on, checked); the houses are
    the sampler's, to be reported apart from the model's.
    """
    import time

    import torch
    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    checkpoint = resolve_checkpoint(checkpoint)
    ck = load_checkpoint(checkpoint)
    if ck["kind"] in _FINAL:
        raise UsageError(f"{checkpoint}: a {ck['kind']} checkpoint, expected a {_FINAL[ck['kind']]} checkpoint "
                         "(the last stage's, or the run directory)")
    device = device or ("cuda" if torch.cuda.is_available() else "cpu")
    pre = None
    if prefix is not None and ck["kind"] != "transformer":
        raise UsageError("polygen samples whole houses: --prefix is for 3dwire and meshgpt")
    if prefix is not None:
        _, ae, tf = build_models(ck, device)
        pre = prefix_tokens(ae, _read_house(Path(prefix)), keep, ck.get("segment_order", "semantic"), device,
                            marker_base=tf.marker_base if tf.markers else None)
    if ck["kind"] == "segment" and (conditions is not None or guidance != 1.0):
        raise UsageError("polygen samples unconditionally: --condition and --guidance are for 3dwire")
    if conditions is None and guidance != 1.0:
        raise UsageError("--guidance steers towards a condition: give --condition or --condition-file")
    cond_dicts, cond_values = _conditions(ck, conditions, n)
    if tries < 1:
        raise UsageError(f"--tries {tries}: give at least 1")
    if tries > 1 and cond_dicts is None:
        raise UsageError("--tries draws again until a house obeys its condition: give --condition or --condition-file")
    if cap_rooms and cond_dicts is None:
        raise UsageError("--cap-rooms caps the rooms a condition asks for: give --condition or --condition-file")
    if inside < 0:
        raise UsageError(f"--inside {inside}: give 0 (off) or the redraws a segment may take")
    if inside and ck["kind"] == "segment":
        raise UsageError("--inside is for 3dwire and meshgpt checkpoints (polygen draws its vertices first)")
    if inside and inside_tol < 0:
        raise UsageError(f"--inside-tol {inside_tol}: give 0 or more bins")
    model, order, top_k, extra, draw = _sampler(ck, device, temperature, top_k, top_p, max_segments, pre, cache,
                                                guidance, cap_rooms, (inside, inside_tol) if inside else None)
    out = Path(out)
    _prepare_out(out, overwrite)
    houses: list[House] = []
    invalid: list[dict[str, Any]] = []
    files: list[str] = []
    written_conditions: list[dict[str, Any]] = []
    bar = tqdm(total=n, desc="sample", unit="house", disable=not progress)
    if tries > 1:
        outcomes, rejection = _draw_until_obeyed(draw, n, batch, seed, tries, cond_dicts, cond_values, bar,
                                                 device)
        extra = {**extra, "rejection": rejection}
    else:
        outcomes = {}
        k = 0
        while len(outcomes) < n:
            b = min(batch, n - len(outcomes))
            g = torch.Generator(device=device).manual_seed(int(np.random.SeedSequence([seed, k]).generate_state(1)[0]))
            first = len(outcomes)
            decoded, lengths = draw(b, g, None if cond_values is None else cond_values[first: first + b],
                                    lambda: bar.update(1))
            for i, d in enumerate(decoded):
                outcomes[first + i] = (d, k, i, int(lengths[i]))
            k += 1
    for index in range(n):
        d, k, i, length = outcomes[index]
        cond = {} if cond_dicts is None else {"condition": cond_dicts[index]}
        if d.house is None:
            invalid.append({"index": index, "batch": k, "row": i, "segments": length, "reason": d.problem, **cond})
        else:
            if cond_dicts is not None:
                written_conditions.append(cond_dicts[index])
            files.append(f"{index:05d}.npz")
            write_official_file(out / files[-1], d.house.vertices, d.house.lines)
            houses.append(d.house)
    bar.close()
    if "inside" in extra:
        rule = extra["inside"]
        extra = {**extra, "inside": {"tries": rule.tries, "tol_bins": rule.tol, "overhang_bins": rule.overhang,
                                     "lag": rule.lag, "window": rule.window, **rule.stats.to_dict()}}
    write_dataset(out / "v1", {SAMPLES_SPLIT: HouseSet.from_houses(houses, order)},
                  parameters={"checkpoint": str(checkpoint.resolve()), "seed": seed})
    manifest = SamplesManifest(
        checkpoint=str(checkpoint.resolve()), step=int(ck["step"]), config=ck["config"], dataset=ck.get("dataset"),
        split=ck.get("split", "train"), seed=seed, temperature=temperature, top_k=top_k, batch=batch,
        prefix=str(prefix) if prefix is not None else None, keep=keep if prefix is not None else None,
        requested=n, files=files, invalid=invalid, model=model, extra=extra,
        **({"conditions": written_conditions} if cond_dicts is not None else {}),
    )
    write_samples_manifest(out, manifest)
    return SampleReport(out, len(houses), invalid, time.perf_counter() - t0, extra.get("rejection"),
                        extra.get("inside"))


def _draw_until_obeyed(draw, n: int, batch: int, seed: int, tries: int, cond_dicts: list, cond_values: np.ndarray,
                       bar, device="cpu") -> tuple[dict[int, tuple], dict[str, Any]]:
    """Rejection sampling: each house drawn until it decodes to a valid house that satisfies its condition, at
    most ``tries`` times. Batches hold the houses still drawing, lowest index first; batch ``k`` draws from a
    generator seeded with ``(seed, k)``, so the same seed, batch size and ``tries`` give the same houses (a
    house's first draw is not the one ``tries=1`` gives it: the later batches mix in houses drawn again).

    Returns
    -------
    outcomes : dict
        Index to ``(Decoded, batch, row, segments)`` of the draw kept: the first that obeys, else the last valid
        one, else the last.
    rejection : dict
        ``tries``; ``draws`` and ``obeyed``, in all; ``first_obeyed``, the houses whose first draw obeyed (one
        draw per house, whatever its condition: the model's own rate); and per house, in index order,
        ``per_house``: ``{"draws": int, "obeys": bool, "first": "obeys" | "misses" | "invalid"}``.
    """
    import torch

    from housewire_data.condition import Condition, check_condition

    wanted = [Condition.from_dict(c) if c is not None else Condition() for c in cond_dicts]
    pending = list(range(n))
    used = [0] * n
    kept: dict[int, tuple] = {}
    obeys = [False] * n
    first = [""] * n
    draws = obeyed = 0
    k = 0
    while pending:
        rows = pending[:batch]
        g = torch.Generator(device=device).manual_seed(int(np.random.SeedSequence([seed, k]).generate_state(1)[0]))
        decoded, lengths = draw(len(rows), g, cond_values[rows])
        for i, (index, d) in enumerate(zip(rows, decoded)):
            used[index] += 1
            draws += 1
            ok = d.house is not None and bool(check_condition(d.house, wanted[index])["all"])
            obeyed += ok
            if used[index] == 1:
                first[index] = "obeys" if ok else ("misses" if d.house is not None else "invalid")
            if ok or d.house is not None or index not in kept or kept[index][0].house is None:
                kept[index] = (d, k, i, int(lengths[i]))
            if ok or used[index] == tries:
                obeys[index] = ok
                pending.remove(index)
                bar.update(1)
        k += 1
    return kept, {"tries": tries, "draws": draws, "obeyed": obeyed, "first_obeyed": first.count("obeys"),
                  "per_house": [{"draws": used[i], "obeys": obeys[i], "first": first[i]} for i in range(n)]}
