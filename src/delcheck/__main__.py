from delcheck.cli import entry

entry()
