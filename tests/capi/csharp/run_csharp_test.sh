#!/bin/sh
# run_csharp_test.sh CLI SESSION WORKDIR DEIXIS_CS TEST_CS C_LAYOUT LIBDIR SANITIZE ASAN_RUNTIME
# Builds the Unity package's Deixis.cs with the test Mains using Mono's mcs
# (DeixisTest: layout, demo session against the CLI, errors; SampleTest: the
# sample component on a Humanoid stand-in; ReadmeExample: the README's C#),
# and runs them with mono against LIBDIR/libdeixis.so. Exit 77 (skipped)
# without mcs or mono.
set -u
cli=$1 session=$2 dir=$3 deixis_cs=$4 test_cs=$5 c_layout=$6 libdir=$7 sanitize=$8 asan_runtime=$9
for tool in mcs mono; do
  command -v "$tool" > /dev/null || { echo "skipped: $tool not found (Debian: apt-get install mono-mcs mono-runtime)"; exit 77; }
done
mkdir -p "$dir" || exit 1
mcs -nologo -warnaserror -target:exe -out:"$dir/DeixisTest.exe" "$deixis_cs" "$test_cs" || exit 1
# The package's sample component on a stand-in of the UnityEngine types it uses (run below).
here=$(dirname "$0")
sample="$(dirname "$deixis_cs")/../Samples~/HumanoidRetargeting/DeixisAvatarDriver.cs"
mcs -nologo -warnaserror -target:exe -define:UNITY_5_3_OR_NEWER -out:"$dir/SampleTest.exe" \
  "$here/UnityStubs.cs" "$deixis_cs" "$sample" "$here/SampleTest.cs" || { echo "the Unity sample does not compile" >&2; exit 1; }
# The README's C# example, built and run as written.
mcs -nologo -warnaserror -target:exe -out:"$dir/ReadmeExample.exe" "$deixis_cs" "$here/ReadmeExample.cs" || exit 1
"$c_layout" > "$dir/layout.txt" || exit 1
"$cli" retarget --out "$dir/cli.csv" "$session" || { echo "deixis retarget failed" >&2; exit 1; }
case "$sanitize" in
  ON|on|1|TRUE|true|YES|yes)
    # libdeixis.so is ASan-instrumented: mono needs the runtime first in the
    # process. Mono's own allocations at exit are not ours: no leak check.
    [ -n "$asan_runtime" ] && [ -f "$asan_runtime" ] ||
      { echo "skipped: sanitizer build without Clang's shared ASan runtime (the C tests cover the sanitizers)"; exit 77; }
    export LD_PRELOAD="$asan_runtime"
    export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
    ;;
esac
export LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
sh "$here/../expect_output.sh" "avatar fingertip at " mono --debug "$dir/ReadmeExample.exe" || exit 1
mono --debug "$dir/SampleTest.exe" "$session" || exit 1
mono --debug "$dir/SampleTest.exe" "$session" left || exit 1
exec mono --debug "$dir/DeixisTest.exe" "$session" "$dir/cli.csv" "$dir/layout.txt"
