"""Factory floors: the layout format a person writes (layout.py, bundled ones in layouts/),
its build into a SUMO network with SUMO's own netconvert (build.py), netedit on a built
floor (edit.py), and the one-line-error argument parser every command uses (cli.py)."""
