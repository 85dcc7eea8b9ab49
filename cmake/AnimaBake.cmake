# Bake steps as build-system commands (filled in by the content pipeline).
