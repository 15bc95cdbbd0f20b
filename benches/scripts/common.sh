# Sourced by the scripts here.
# one_problem FILE.json[:INDEX] OUT: problem INDEX (0 by default; a file may hold one problem
# object or an array of them) of a qp-json file, its stored solution dropped, written to OUT.
one_problem() {
  local f=${1%%:*} k=0
  [ "$1" != "$f" ] && k=${1##*:}
  python3 -c "
import json, sys
d = json.load(open(sys.argv[1])); d = d[int(sys.argv[2])] if isinstance(d, list) else d
d.pop('solution', None); json.dump(d, open(sys.argv[3], 'w'))" "$f" "$k" "$2"
}
