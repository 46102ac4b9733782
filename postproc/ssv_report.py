"""The SSV report of a run folder (scaledem/analysis/ssv_report.py).
    /usr/bin/python3 postproc/ssv_report.py runs/ssv_default      (make ssv-report)"""
import sys

from scaledem.analysis.ssv_report import main

if __name__ == "__main__":
    main(sys.argv[1:])
