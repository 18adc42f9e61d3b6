from delcheck.cli import main

main()
