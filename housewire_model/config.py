"""The models' configuration: dataclasses with presets.

``model`` is ``3dwire`` (the paper's model, the reference), ``meshgpt`` or
``polygen`` (the paper's baselines, adapted to line segments). For each,
``tiny`` trains on a CPU in minutes (tests, the demo) and ``paper`` has the
published sizes; ``small`` (3dwire) learns the synthetic-plan distribution on
a 2-core CPU in one to two and a half hours (the shipped checkpoint). Sources in
docs/model.md. Any preset can be overridden
from a TOML or YAML file (the same nesting as :meth:`ModelConfig.to_dict`)
and from ``key=value`` options with dotted keys (``autoencoder.dim=128``).
The full config is stored in every checkpoint.

Ablations of the paper's Table 5 are switches:

* ``autoencoder.encoder_attention = false``: no local attention in the encoder;
* ``autoencoder.quantizer = "vq"``: residual VQ instead of residual LFQ;
* ``transformer.coarse_to_fine = false``: one flat transformer over the tokens;
* the z-y-x order is a dataset built with ``hwire build-dataset --order zyx``.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from housewire_data.format.errors import UsageError

__all__ = [
    "MODELS",
    "STAGES",
    "AutoencoderConfig",
    "TransformerConfig",
    "PolyGenConfig",
    "TrainConfig",
    "ModelConfig",
    "PRESETS",
    "preset",
    "load_config",
    "apply_overrides",
]

#: The models ``hwire train --model`` trains.
MODELS = ("3dwire", "meshgpt", "polygen")
#: Each model's training stages, in order; the last stage's checkpoint samples.
STAGES = {"3dwire": ("autoencoder", "transformer"), "meshgpt": ("autoencoder", "transformer"),
          "polygen": ("vertex", "segment")}


@dataclass
class AutoencoderConfig:
    n_bins: int = 128  # coordinate quantization (features and logits)
    coord_emb: int = 64  # per endpoint coordinate
    length_emb: int = 16
    direction_emb: int = 64  # per direction component
    midpoint_emb: int = 16  # per midpoint coordinate
    angle_emb: int = 16
    dim: int = 192  # feature projection, codes, decoder width
    sage_dims: tuple[int, ...] = (64, 128, 256, 256, 384)  # SAGEConv layers
    encoder_attention: bool = True  # ablation: False drops the encoder's local attention
    encoder_attn_depth: int = 4
    decoder_attn_depth: int = 2  # the paper's text (its config has 8)
    attn_window: int = 64
    attn_heads: int = 8
    attn_dim_head: int = 32
    quantizer: str = "lfq"  # "lfq" residual lookup-free, "vq" residual VQ (ablation)
    codebook_size: int = 8192
    num_quantizers: int = 2
    commitment_weight: float = 1.0  # must be 1: 0 collapses the codebook (notes)
    entropy_weight: float = 0.1
    aux_weight: float = 0.1  # total loss = CE + aux_weight * quantizer loss
    resnet_blocks: int = 16  # squeeze-excitation 1D ResNet blocks of the decoder
    conv_kernel: int = 7
    causal_decoder: bool = False  # the decoder reads each segment's codes and the earlier ones only (segment by segment as sampled); off: the paper's
    blur_sigma: float = 0.4  # Gaussian-blurred one-hot target, in bins


@dataclass
class TransformerConfig:
    coarse_to_fine: bool = True  # ablation: False is one flat transformer over all tokens
    dim: int = 512
    coarse_depth: int = 12
    fine_depth: int = 2
    heads: int = 16
    dim_head: int = 64
    num_mem_kv: int = 4
    coarse_gateloop: int = 2
    fine_gateloop: int = 2
    max_segments: int = 400  # sequences hold this many segments plus the end token
    rotary: bool = False  # rotary (relative) positions in the decoders' attention, besides the absolute embedding
    fine_context: int = 0  # the fine stage also reads the tokens of this many previous segments (0: the paper's)
    room_tokens: bool = False  # a room-type marker segment before each room component (decoded rooms get a type)
    conditional: bool = False  # learned prefix embeddings of a condition (rooms, roof, footprint): hwire train --conditional
    remaining_counts: bool = False  # conditional with room_tokens: each segment also reads how many rooms of each asked class are left
    geometry_input: bool = False  # each complete segment's tokens also read their vertices' coordinates (Fourier features); off: the paper's model
    geometry_frequencies: int = 7  # Fourier features per axis: sin and cos of 2^k pi x, k = 0 .. n - 1 (x the bin centre in [-1, 1])
    geometry_bins: int = 128  # the coordinates' quantization (must be autoencoder.n_bins)
    geometry_lag: int = 8  # a segment's decoded position is read this many code segments after it (the decoder reads both sides)
    geometry_decoded: bool = False  # training reads the positions the autoencoder decodes the house's codes to (as the sampler reads them), not the house's own
    footprint_input: bool = False  # each code segment after the exterior also reads the exterior's decoded box (Fourier features); off: the paper's model
    vertex_head: float = 0.0  # > 0: an auxiliary head predicts each segment's endpoint bins from the coarse stage; its cross-entropy times this is added in training (sampling reads none); 0: none, the paper's
    condition_dropout: float = 0.1  # training: the whole condition dropped (free) for classifier-free guidance
    attribute_dropout: float = 0.2  # training: each of rooms, roof, footprint dropped alone


@dataclass
class PolyGenConfig:
    """PolyGen (Nash et al. 2020) adapted to wireframes: a vertex model over
    z-y-x sorted quantized vertices, 3 tokens a vertex and a stop token, and a
    segment model whose pointer network picks each segment's two vertices."""

    n_bins: int = 128  # coordinate quantization (7 bits)
    max_vertices: int = 272  # 816 tokens of the vertex model, the paper's setting
    max_segments: int = 408  # 816 tokens of the segment model
    dim: int = 256
    vertex_depth: int = 12  # vertex model decoder layers
    encoder_depth: int = 8  # segment model: the vertex encoder's layers
    segment_depth: int = 12  # segment model decoder layers (cross-attending to the vertex encodings)
    heads: int = 8
    dim_head: int = 32
    ff_mult: int = 4
    dropout: float = 0.0
    top_p: float = 0.9  # nucleus sampling, as PolyGen samples


@dataclass
class TrainConfig:
    batch_size: int = 8
    lr: float = 1e-4
    betas: tuple[float, float] = (0.9, 0.99)
    weight_decay: float = 0.0
    warmup_steps: int = 500
    steps: int = 100_000
    grad_clip: float = 1.0
    ema_decay: float = 0.999  # autoencoder only
    checkpoint_every: int = 1000
    snapshot_every: int = 0  # also keep STAGE/snapshots/step-NNNNNN.pt (no optimizer) every this many steps; 0: none
    log_every: int = 10
    augment: bool = True  # rotations, mirror, scale, shift (housewire_data.augment)
    seed: int = 0


@dataclass
class ModelConfig:
    name: str = "paper"
    model: str = "3dwire"  # 3dwire | meshgpt | polygen
    order: str = "semantic"  # the segment order it learns (houses are put in it): semantic | zyx
    autoencoder: AutoencoderConfig = field(default_factory=AutoencoderConfig)
    transformer: TransformerConfig = field(default_factory=TransformerConfig)
    polygen: PolyGenConfig = field(default_factory=PolyGenConfig)
    train_autoencoder: TrainConfig = field(default_factory=TrainConfig)
    train_transformer: TrainConfig = field(default_factory=lambda: TrainConfig(grad_clip=0.5))
    train_vertex: TrainConfig = field(default_factory=TrainConfig)
    train_segment: TrainConfig = field(default_factory=TrainConfig)

    @property
    def stages(self) -> tuple[str, ...]:
        return STAGES[self.model]

    def train_config(self, stage: str) -> TrainConfig:
        return getattr(self, f"train_{stage}")

    def to_dict(self) -> dict[str, Any]:
        return json.loads(json.dumps(dataclasses.asdict(self)))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ModelConfig":
        cfg = cls()
        _update(cfg, d, "")
        return cfg


def _tiny() -> ModelConfig:
    return ModelConfig(
        name="tiny",
        autoencoder=AutoencoderConfig(
            coord_emb=32, length_emb=8, direction_emb=16, midpoint_emb=8, angle_emb=8, dim=128,
            sage_dims=(64, 128), encoder_attn_depth=1, decoder_attn_depth=1, attn_window=32,
            attn_heads=4, attn_dim_head=32, codebook_size=1024, resnet_blocks=2,
        ),
        transformer=TransformerConfig(
            dim=128, coarse_depth=4, fine_depth=1, heads=4, dim_head=32, coarse_gateloop=1, fine_gateloop=0,
        ),
        train_autoencoder=TrainConfig(lr=2e-3, warmup_steps=50, steps=2000, ema_decay=0.99,
                                      checkpoint_every=200, batch_size=8),
        train_transformer=TrainConfig(lr=1e-3, warmup_steps=50, steps=2000, grad_clip=0.5,
                                      checkpoint_every=200, batch_size=8),
    )


def _small() -> ModelConfig:
    """What learns the synthetic-plan distribution on a 2-core CPU in one to two and a
    half hours of training (docs/model.md, "The small preset"): the tiny
    autoencoder with a codebook of 128 codes a level (fewer, more frequent
    tokens: the transformer learns them several times faster than 1,024), and
    a transformer whose fine stage cross-attends to the tokens of the previous
    8 segments (where 99.97 % of repeated vertices last appeared), so that it
    copies shared vertices instead of recalling them through one vector.
    Augmentation is off: rotations, scales and shifts multiply the patterns
    to learn, and at this budget cost more than they give."""
    return ModelConfig(
        name="small",
        autoencoder=AutoencoderConfig(
            coord_emb=32, length_emb=8, direction_emb=16, midpoint_emb=8, angle_emb=8, dim=128,
            sage_dims=(64, 128), encoder_attn_depth=1, decoder_attn_depth=1, attn_window=32,
            attn_heads=4, attn_dim_head=32, codebook_size=128, resnet_blocks=2,
        ),
        transformer=TransformerConfig(
            dim=128, coarse_depth=4, fine_depth=1, heads=4, dim_head=32, coarse_gateloop=1, fine_gateloop=0,
            rotary=True, fine_context=8,
        ),
        train_autoencoder=TrainConfig(lr=2e-3, warmup_steps=100, steps=4000, ema_decay=0.99, augment=False,
                                      checkpoint_every=500, snapshot_every=1000, batch_size=8),
        train_transformer=TrainConfig(lr=3e-3, warmup_steps=100, steps=6000, grad_clip=0.5, augment=False,
                                      checkpoint_every=500, snapshot_every=1000, batch_size=8),
    )


def _meshgpt(base: ModelConfig, codebook_size: int, max_segments: int = 406) -> ModelConfig:
    """MeshGPT adapted to segments, on a 3dwire config's sizes: a SAGEConv
    encoder without attention, a residual VQ with a learned codebook (not
    lookup-free), per-vertex codes, a decoder without attention, and one flat
    decoder over the codes in z-y-x order with no semantic grouping (1624
    tokens, the paper's setting, are 406 segments)."""
    return dataclasses.replace(
        base, model="meshgpt", order="zyx",
        autoencoder=dataclasses.replace(base.autoencoder, quantizer="vq", encoder_attention=False, decoder_attn_depth=0,
                                        codebook_size=codebook_size),
        transformer=dataclasses.replace(base.transformer, coarse_to_fine=False, coarse_gateloop=0, fine_gateloop=0,
                                        max_segments=max_segments, fine_context=0, rotary=False),
    )


def _meshgpt_tiny() -> ModelConfig:
    return _meshgpt(_tiny(), codebook_size=1024)


def _meshgpt_paper() -> ModelConfig:
    """MeshGPT's published sizes (docs/model.md): SAGEConv (64, 128, 256, 256, 576), 2 quantizers of 16,384
    codes, a GPT-2-medium-like decoder (24 layers, 16 heads, 768 dims), lr 1e-4."""
    cfg = _meshgpt(ModelConfig(name="paper"), codebook_size=16384)
    return dataclasses.replace(
        cfg, autoencoder=dataclasses.replace(cfg.autoencoder, sage_dims=(64, 128, 256, 256, 576)),
        transformer=dataclasses.replace(cfg.transformer, dim=768, coarse_depth=24, fine_depth=0, heads=16,
                                        dim_head=48, num_mem_kv=0),
    )


def _polygen_tiny() -> ModelConfig:
    return ModelConfig(
        name="tiny", model="polygen", order="zyx",
        polygen=PolyGenConfig(dim=128, vertex_depth=4, encoder_depth=2, segment_depth=4, heads=4, dim_head=32),
        train_vertex=TrainConfig(lr=1e-3, warmup_steps=50, steps=2000, checkpoint_every=200, batch_size=8),
        train_segment=TrainConfig(lr=1e-3, warmup_steps=50, steps=2000, checkpoint_every=200, batch_size=8),
    )


def _polygen_paper() -> ModelConfig:
    """PolyGen's published sizes (docs/model.md): dim 512, feed-forward 2048, 8 heads; the vertex model 24
    layers, the face (here: segment) model's encoder 10 and decoder 14; dropout 0.4; top-p 0.9."""
    return ModelConfig(
        name="paper", model="polygen", order="zyx",
        polygen=PolyGenConfig(dim=512, vertex_depth=24, encoder_depth=10, segment_depth=14, heads=8, dim_head=64,
                              ff_mult=4, dropout=0.4, top_p=0.9),
        train_vertex=TrainConfig(lr=3e-4, warmup_steps=5000, steps=500_000, batch_size=8),
        train_segment=TrainConfig(lr=3e-4, warmup_steps=5000, steps=500_000, batch_size=8),
    )


#: Presets by model, then name.
PRESETS = {
    "3dwire": {"paper": ModelConfig, "small": _small, "tiny": _tiny},
    "meshgpt": {"paper": _meshgpt_paper, "tiny": _meshgpt_tiny},
    "polygen": {"paper": _polygen_paper, "tiny": _polygen_tiny},
}


def preset(name: str, model: str = "3dwire") -> ModelConfig:
    """A preset by name: ``tiny`` or ``paper`` for every model, ``small`` for 3dwire."""
    if model not in PRESETS:
        raise UsageError(f"unknown model {model!r} (known: {', '.join(MODELS)})")
    if name not in PRESETS[model]:
        raise UsageError(f"unknown config preset {name!r} for {model} (known: {', '.join(PRESETS[model])})")
    return PRESETS[model][name]()


def _coerce(value: Any, like: Any, key: str) -> Any:
    if isinstance(like, bool):
        if isinstance(value, str):
            if value.lower() in ("1", "true", "yes", "on"):
                return True
            if value.lower() in ("0", "false", "no", "off"):
                return False
            raise UsageError(f"config {key}: expected true or false, got {value!r}")
        return bool(value)
    if isinstance(like, tuple):
        if isinstance(value, str):
            value = [v for v in value.strip("()[] ").split(",") if v.strip()]
        items = list(value)
        kind = type(like[0]) if like else float
        return tuple(_coerce(v, kind(0), key) for v in items)
    try:
        if isinstance(like, int):
            f = float(value)
            if f != int(f):
                raise ValueError
            return int(f)
        if isinstance(like, float):
            return float(value)
    except (TypeError, ValueError):
        raise UsageError(f"config {key}: expected a {type(like).__name__}, got {value!r}") from None
    return str(value)


def _update(obj: Any, d: Mapping[str, Any], prefix: str) -> None:
    names = {f.name for f in dataclasses.fields(obj)}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if k not in names:
            raise UsageError(f"unknown config key {key!r} (known: {', '.join(sorted(names))})")
        cur = getattr(obj, k)
        if dataclasses.is_dataclass(cur):
            if not isinstance(v, Mapping):
                raise UsageError(f"config {key}: expected a table of settings")
            _update(cur, v, key + ".")
        else:
            setattr(obj, k, _coerce(v, cur, key))


def apply_overrides(cfg: ModelConfig, overrides: Mapping[str, Any] | list[str]) -> ModelConfig:
    """Set dotted keys (``{"autoencoder.dim": 128}`` or ``["autoencoder.dim=128"]``)."""
    if not isinstance(overrides, Mapping):
        pairs = {}
        for item in overrides:
            if "=" not in item:
                raise UsageError(f"config override {item!r}: expected KEY=VALUE")
            k, v = item.split("=", 1)
            pairs[k.strip()] = v.strip()
        overrides = pairs
    for key, value in overrides.items():
        nested: dict[str, Any] = {}
        cur = nested
        parts = key.split(".")
        for p in parts[:-1]:
            cur = cur.setdefault(p, {})
        cur[parts[-1]] = value
        _update(cfg, nested, "")
    return cfg


def load_config(spec: str | Path = "tiny", overrides: Mapping[str, Any] | list[str] = (),
                model: str = "3dwire") -> ModelConfig:
    """A preset name of ``model`` or a TOML/YAML file, then overrides.

    A file may name its base preset with ``preset = "tiny"`` (default
    ``paper``) and its model with ``model = "polygen"`` (default ``model``).
    """
    spec = str(spec)
    if model not in PRESETS:
        raise UsageError(f"unknown model {model!r} (known: {', '.join(MODELS)})")
    if spec in PRESETS[model]:
        cfg = preset(spec, model)
    else:
        path = Path(spec)
        if not path.is_file():
            raise UsageError(f"{path}: no such config file and no preset of that name "
                             f"(presets of {model}: {', '.join(PRESETS[model])})")
        d = _read_config_file(path)
        base = d.pop("preset", "paper")
        cfg = preset(base, str(d.pop("model", model)))
        try:
            _update(cfg, d, "")
        except UsageError as e:
            raise UsageError(f"{path}: {e}") from None
    return apply_overrides(cfg, overrides)


def _read_config_file(path: Path) -> dict[str, Any]:
    text = path.read_text()
    if path.suffix == ".toml":
        import tomllib

        try:
            return tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise UsageError(f"{path}: not valid TOML ({e})") from None
    if path.suffix in (".yaml", ".yml"):
        try:
            import yaml
        except ImportError:
            raise UsageError(f"{path}: YAML configs need PyYAML (pip install pyyaml), or use TOML") from None
        try:
            d = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise UsageError(f"{path}: not valid YAML ({e})") from None
        if not isinstance(d, dict):
            raise UsageError(f"{path}: expected a mapping of settings")
        return d
    raise UsageError(f"{path}: config files are .toml, .yaml or .yml")
