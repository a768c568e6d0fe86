#!/bin/sh
# run_against_cli.sh CLI SESSION WORKDIR CLIENT [OPTIONS...]: writes
# `deixis retarget OPTIONS`'s output for SESSION to WORKDIR/cli.csv, then runs
# CLIENT OPTIONS SESSION WORKDIR/cli.csv.
set -u
cli=$1 session=$2 dir=$3 client=$4
shift 4
mkdir -p "$dir" || exit 1
"$cli" retarget "$@" --out "$dir/cli.csv" "$session" || { echo "run_against_cli: deixis retarget failed" >&2; exit 1; }
exec "$client" "$@" "$session" "$dir/cli.csv"
