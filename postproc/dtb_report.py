"""The DTB report of a run folder (scaledem/analysis/dtb_report.py).
    /usr/bin/python3 postproc/dtb_report.py runs/dtb_case_I_default      (make dtb-report)"""
import os
import sys

# a command-line runner: the package from the repository it sits in
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from scaledem.analysis.dtb_report import main  # noqa: E402

if __name__ == "__main__":
    main(sys.argv[1:])
