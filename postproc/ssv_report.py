"""The SSV report of a run folder (scaledem/analysis/ssv_report.py).
    /usr/bin/python3 postproc/ssv_report.py runs/ssv_default      (make ssv-report)"""
import os
import sys

# a command-line runner: the package from the repository it sits in
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from scaledem.analysis.ssv_report import main  # noqa: E402

if __name__ == "__main__":
    main(sys.argv[1:])
