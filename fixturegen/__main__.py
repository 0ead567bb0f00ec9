from fixturegen.cli import main

raise SystemExit(main())
