"""Regenerate urdf/panda_gaz.urdf from example-robot-data's panda and Gaz et al. (2019)."""

from pathlib import Path

from fcc_pin.model.panda_gaz import write_panda_gaz_urdf

if __name__ == "__main__":
    dest = Path(__file__).resolve().parent.parent / "urdf" / "panda_gaz.urdf"
    print(f"wrote {write_panda_gaz_urdf(dest)}")
