"""``python -m hwire`` (what ``torchrun ... -m hwire train`` runs)."""

from .main import main

__all__ = ["main"]

if __name__ == "__main__":
    main()
