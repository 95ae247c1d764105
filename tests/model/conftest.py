"""Model fixtures: the tiny model trained on the 16 houses of ``tiny_dataset``
(tests/conftest.py): its autoencoder once per run (shared by the xdist
workers), then its transformer once per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.helpers import overfit_config


#: Steps of the session's memorizing run. At 125 the transformer's last batch accuracy is over 0.98, 3 of 4 samples
#: copy a training house and the exterior's argmax completion is exact; at 100 the accuracy is 0.957 and no sample
#: copies one (seeds 3 to 6), so it keeps 125 (docs/testing.md). The autoencoder keeps 250: the
#: conditional transformer of tests/model/test_conditional.py, trained through it on other houses, needs them.
#: (That test once seemed to need this transformer's 200 steps too; it never reads this transformer, and passes
#: with it trained in another process, where nothing of this run but the autoencoder reaches it.)
TRAINED_RUN_STEPS = (250, 125)


@pytest.fixture(scope="session")
def memorizing_autoencoder(tiny_dataset, tmp_path_factory) -> Path:
    """The autoencoder stage of ``trained_run`` (its ``autoencoder/`` folder), trained once per run: under
    pytest-xdist the first worker to ask trains it, the other waits for it (``tests.helpers.made_once``), so
    ``trained_run``'s transformer and ``conditional_run`` (tests/model/test_conditional.py) can train at the
    same time on the two workers."""
    from housewire_model.train import train_autoencoder
    from tests.helpers import made_once

    def make(out):
        train_autoencoder(tiny_dataset, out, overfit_config(*TRAINED_RUN_STEPS), device="cpu", progress=False)

    return made_once(tmp_path_factory, "memorizing-autoencoder", make) / "autoencoder"


@pytest.fixture(scope="session")
def trained_run(tiny_dataset, memorizing_autoencoder, tmp_path_factory) -> Path:
    """runs/overfit with both stages trained to memorize the 16 houses (``TRAINED_RUN_STEPS``): a copy of
    ``memorizing_autoencoder``, then the transformer on it, as ``housewire_model.train.train`` runs them."""
    import shutil

    from housewire_model.train import train_transformer

    out = tmp_path_factory.mktemp("run") / "overfit"
    shutil.copytree(memorizing_autoencoder, out / "autoencoder")
    train_transformer(tiny_dataset, out, overfit_config(*TRAINED_RUN_STEPS), out / "autoencoder" / "last.pt",
                      device="cpu", progress=False)
    return out
