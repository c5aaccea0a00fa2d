import sys

from deltaph.cli import main

sys.exit(main())
