"""The DTB report of a run folder (scaledem/analysis/dtb_report.py).
    /usr/bin/python3 postproc/dtb_report.py runs/dtb_case_I_default      (make dtb-report)"""
import sys

from scaledem.analysis.dtb_report import main

if __name__ == "__main__":
    main(sys.argv[1:])
