"""benchmarks/faults.py end to end: built houses read from a dataset split, every share 0."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "faults.py"


def test_faults_script_reports_a_dataset_split(tiny_dataset, tmp_path):
    out = tmp_path / "faults.json"
    r = subprocess.run([sys.executable, str(SCRIPT), str(tiny_dataset), "--json", str(out)],
                       capture_output=True, text=True, check=True)
    row = json.loads(out.read_text())[str(tiny_dataset)]
    assert row["houses"] == 4  # the test split
    assert row["dangling_pct"] == {"exterior": 0.0, "rooms": 0.0, "roof": 0.0} and row["rooms_outside_pct"] == 0.0
    assert row["off_axis_pct"] == {"exterior": 0.0, "rooms": 0.0}
    assert str(tiny_dataset) in r.stdout and "rooms out" in r.stdout and "off-axis" in r.stdout and "pooled" not in r.stdout


def test_faults_script_pools_its_inputs(tiny_dataset, tmp_path):
    out = tmp_path / "faults.json"
    subprocess.run([sys.executable, str(SCRIPT), str(tiny_dataset), str(tiny_dataset), "--split", "all", "--pool",
                    "--json", str(out)], capture_output=True, text=True, check=True)
    rows = json.loads(out.read_text())
    assert rows[str(tiny_dataset)]["houses"] == 20 and rows["pooled"]["houses"] == 40
    assert rows["pooled"]["roof_segments"] == rows[str(tiny_dataset)]["roof_segments"]
