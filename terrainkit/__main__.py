from terrainkit.cli import main

main()
