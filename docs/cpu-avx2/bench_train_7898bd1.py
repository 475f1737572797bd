"""Run 7898bd1's bench-train with only its float32 rows (its bf16 rows are emulated here)."""
import sys
import grasprepro.cli.bench_train as bt
bt.SETTINGS = tuple(s for s in bt.SETTINGS if not s[1])
from grasprepro.cli import main
sys.argv = ["grasprepro", "bench-train"] + sys.argv[1:]
sys.exit(main())
