from monkey_render.cli import main

main()
