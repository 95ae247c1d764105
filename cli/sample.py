"""``hwire sample``: houses from a checkpoint, for a condition where the
checkpoint is conditional; a thin command over
:func:`housewire_model.generate.sample_houses`."""

from __future__ import annotations

from pathlib import Path

import click

from .lock import locked_output
from .model import DEFAULT_RUNS
from .progress import show_progress

__all__ = ["sample_cmd"]


@click.command("sample")
@click.option("--checkpoint", type=click.Path(path_type=Path), default=DEFAULT_RUNS / "tiny" / "transformer" / "last.pt",
              show_default=True, help="A run directory (its last stage's last.pt) or a final-stage checkpoint "
              "(transformer or segment: it carries its first stage).")
@click.option("-n", "count", type=click.IntRange(min=1), default=16, show_default=True, help="How many houses.")
@click.option("-o", "--out", type=click.Path(path_type=Path), default=Path("samples"), show_default=True)
@click.option("--temperature", type=click.FloatRange(min=0.0), default=1.0, show_default=True, help="0 is the argmax.")
@click.option("--top-k", type=click.IntRange(min=1), default=None,
              help="Keep the K likeliest tokens (default: 10 % of the vocabulary; not polygen).")
@click.option("--top-p", type=click.FloatRange(min=0.0, max=1.0, min_open=True), default=None,
              help="polygen: nucleus sampling (default: the config's, 0.9 as PolyGen).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--batch", type=click.IntRange(min=1), default=16, show_default=True, help="Sequences sampled together.")
@click.option("--device", default=None, help="cpu, cuda ... (default: cuda when available).")
@click.option("--max-segments", type=click.IntRange(min=1), default=None, help="Stop a house at this many segments.")
@click.option("--prefix", type=click.Path(path_type=Path), default=None, help="Complete this house (a .npz of one house).")
@click.option("--keep", default="exterior", show_default=True, help="With --prefix: 'exterior' or a number of segments to keep.")
@click.option("--no-cache", is_flag=True, help="Recompute the whole prefix at every step (slow; for comparison).")
@click.option("--overwrite", is_flag=True, help="Replace the samples already in OUT.")
@click.option("--condition", "condition", default=None, metavar="TEXT",
              help='One condition for every sample, e.g. "three bedrooms, two bathrooms and a gable roof".')
@click.option("--condition-file", type=click.Path(path_type=Path), default=None,
              help="One condition per sample: JSON lines (a condition's JSON, or a string in the language).")
@click.option("--guidance", type=float, default=1.0, show_default=True,
              help="Classifier-free guidance: 1 conditional, 0 unconditional, above 1 stronger.")
@click.option("--tries", type=click.IntRange(min=1), default=1, show_default=True,
              help="With a condition: draw each house up to this many times until it obeys (rejection sampling; "
              "the manifest's 'rejection' counts the draws).")
@click.option("--cap-rooms", is_flag=True,
              help="With a condition: never start a room of a class that already has the rooms asked for (its "
              "room-type token is masked).")
@click.option("--inside", type=click.IntRange(min=0), default=0, show_default=True,
              help="The constrained sampler (3dwire, meshgpt; a row of its own, not the model's score): a segment "
              "whose new vertex lies outside the exterior's decoded box is drawn again, up to N times; houses are "
              "drawn one at a time.")
@click.option("--inside-tol", type=click.FloatRange(min=0.0), default=1.0, show_default=True,
              help="With --inside: the bins a vertex may lie outside the box.")
@click.option("--roof", type=click.Choice(["hip", "gable", "mansard", "mixed"]), default=None,
              help="planlift: the builder's roof style for every house (default hip, as build-dataset; mixed: drawn "
              "per house); a condition's roof wins where it names one.")
@click.option("--plans", "plans", type=click.Path(path_type=Path), default=None,
              help="planlift: also write each house's plan here as an RPLAN image (INDEX.png; hwire build-dataset "
              "--seed SEED builds them into the same houses).")
@click.option("--redraws", type=click.IntRange(min=0), default=0, show_default=True,
              help="planlift: draw an outline the sampler's grammar got stuck in again, up to N times a house.")
@click.option("--dry-run", is_flag=True, help="Print the parsed condition(s) as JSON and exit (no checkpoint needed).")
@click.option("--quiet", "-q", is_flag=True)
def sample_cmd(checkpoint, count, out, temperature, top_k, top_p, seed, batch, device, max_segments, prefix, keep,
               no_cache, overwrite, condition, condition_file, guidance, tries, cap_rooms, inside, inside_tol, roof, plans,
               redraws, dry_run, quiet):
    """Sample houses into OUT: published-layout files, a format v1 copy in
    OUT/v1, and OUT/manifest.json (read by ``hwire bench OUT``)."""
    from housewire_model.generate import sample_houses

    conditions = _read_conditions(condition, condition_file, dry_run)
    if dry_run:
        return
    from housewire_model.planlift.samples import is_planlift_checkpoint

    if is_planlift_checkpoint(checkpoint):
        if inside:
            from housewire_data.format.errors import UsageError

            raise UsageError("--inside is for 3dwire and meshgpt: planlift's rooms are inside their exterior by "
                             "construction")
        _sample_planlift(checkpoint, count, out, temperature, top_k, top_p, seed, batch, device, max_segments, prefix,
                         no_cache, overwrite, conditions, guidance, tries, roof, plans, redraws, quiet)
        return
    if roof is not None or plans is not None or redraws:
        from housewire_data.format.errors import UsageError

        raise UsageError("--roof, --plans and --redraws are planlift's (the builder raises its plans); other "
                         "models draw their houses")
    with locked_output(out):
        r = sample_houses(checkpoint, count, out, temperature=temperature, top_k=top_k, seed=seed, batch=batch,
                          device=device, prefix=prefix, keep=keep, max_segments=max_segments, cache=not no_cache,
                          progress=show_progress(quiet), overwrite=overwrite, top_p=top_p, conditions=conditions,
                          guidance=guidance, tries=tries, cap_rooms=cap_rooms, inside=inside, inside_tol=inside_tol)
    click.echo(f"wrote {r.written} houses to {out} in {r.seconds:.1f} s"
               + (f"; {len(r.invalid)} sequences decoded to no valid house (listed in {out}/manifest.json)" if r.invalid else ""))
    if r.inside:
        i = r.inside
        click.echo(f"--inside: {i['redraws']} segments drawn again, {i['given_up']} kept outside after {i['tries']} "
                   f"redraws, of {i['checked']} checked")
    if r.rejection:
        j = r.rejection
        kept = sum(h["obeys"] for h in j["per_house"])
        click.echo(f"{kept} of {count} houses obey their condition after {j['draws']} draws; "
                   f"{j['first_obeyed']} of {count} first draws obeyed "
                   f"({100.0 * j['first_obeyed'] / count:.1f} %, the model's own rate)")


def _sample_planlift(checkpoint, count, out, temperature, top_k, top_p, seed, batch, device, max_segments, prefix,
                     no_cache, overwrite, conditions, guidance, tries, roof, plans, redraws, quiet):
    """``hwire sample`` of a PlanLift checkpoint: plans drawn, raised by the builder."""
    from housewire_data.format.errors import UsageError
    from housewire_model.planlift.samples import sample_planlift

    for given, name in ((max_segments is not None, "--max-segments"), (prefix is not None, "--prefix"),
                        (guidance != 1.0, "--guidance"), (tries != 1, "--tries")):
        if given:
            raise UsageError(f"{name} is not for planlift: it draws whole plans, and obeys a condition's rooms "
                             "by construction (no guidance, no rejection)")
    with locked_output(out):
        r = sample_planlift(checkpoint, count, out, temperature=temperature, top_k=top_k, top_p=top_p, seed=seed,
                            batch=batch, device=device, cache=not no_cache, progress=show_progress(quiet),
                            overwrite=overwrite, conditions=conditions, roof=roof, plans=plans,
                            redraws=redraws)
    click.echo(f"wrote {r.written} houses to {out} in {r.seconds:.1f} s"
               + (f"; {len(r.invalid)} plans the builder could not raise (listed in {out}/manifest.json)"
                  if r.invalid else ""))


def _read_conditions(text, path, dry_run: bool):
    """The conditions of --condition or --condition-file (None for neither); with ``dry_run`` printed as JSON."""
    import json

    from housewire_data.format.errors import UsageError

    if text is not None and path is not None:
        raise UsageError("give --condition or --condition-file, not both")
    if text is None and path is None:
        if dry_run:
            raise UsageError("--dry-run prints the parsed condition: give --condition TEXT or --condition-file FILE")
        return None
    if text is not None:
        from housewire_data.condition import parse_condition

        conditions = [parse_condition(text)]
    else:
        from housewire_model.conditioning import read_condition_file

        conditions = read_condition_file(path)
    if dry_run:
        for c in conditions:
            click.echo(json.dumps(c.to_dict()))
    return conditions
