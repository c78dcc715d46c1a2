import sys

from froxel.app.cli import main

sys.exit(main())
