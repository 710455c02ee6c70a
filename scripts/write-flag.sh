# Sourced (from the repository root) by the scripts that print a generated block and, given
# --write, also write it into its document: sets $write, refuses any other argument (exit 2).
write=false
case "${1:-}" in
  --write) write=true ;;
  "") ;;
  *) echo "usage: bash $0 [--write]" >&2; exit 2 ;;
esac
