from flexwing.cli import main

raise SystemExit(main())
