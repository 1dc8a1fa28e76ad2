#!/usr/bin/env bash
# The fapx program as a new user meets it (issue 17's cases): suggestions for mistyped verbs
# and options, `fapx help`, one exit code per kind of failure in every verb, options that
# need another, hashes as hex in JSON, defaults in --help, render's outputs, --version, a
# directory given as a file, and the generated man pages and completion.
#   cli_ux_test.sh FAPX SOURCE_DIR CASE
set -uo pipefail
fapx="$1"
src="$2"
case_name="$3"
sample="$src/samples/smile_blink.fap"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL ($case_name): $*" >&2; exit 1; }

source "$(dirname "${BASH_SOURCE[0]}")/../common/cli_helpers.sh"

case "$case_name" in
  suggest_verb)
    run 2 encdoe x
    expect_err "^fapx: unknown verb 'encdoe'; did you mean 'encode'\?"
    one_line
    run 2 rendr x.fap
    expect_err "did you mean 'render'"
    run 2 frobnicate
    [[ "$err" != *"did you mean"* ]] || fail "a suggestion for a word near no verb: $err"
    ;;
  suggest_option)
    run 2 encode "$sample" -o "$tmp/x.fapx" --quantt 3
    expect_err "^fapx: encode: unknown option '--quantt'; did you mean '--quant'\?"
    one_line
    run 2 info --jsn "$sample"
    expect_err "did you mean '--json'"
    run 2 --verison
    expect_err "did you mean '--version'"
    ;;
  help)
    run 0 help
    for verb in info import learn synth encode decode stats compare play render; do
      expect_out "$verb"
    done
    expect_out "Exit codes:"
    expect_out "Usage: fapx \[OPTIONS\] SUBCOMMAND"
    run 0 help encode
    expect_out "--patterns-only"
    expect_out "Usage: fapx encode"
    run 2 help encdoe
    expect_err "did you mean 'encode'"
    run 2
    expect_err "a verb is required"
    ;;
  exit_codes)
    # Input: a missing file is 1 in every verb that reads one.
    for verb in info compare encode decode stats render learn; do
      case "$verb" in
        info | compare | stats) run 1 "$verb" "$tmp/missing.fap" ;;
        learn) run 1 learn "$tmp/missing.fap" -o "$tmp/x.fapp" ;;
        render) run 1 render "$tmp/missing.fap" -o "$tmp/x.y4m" ;;
        *) run 1 "$verb" "$tmp/missing.fap" -o "$tmp/x.out" ;;
      esac
      expect_err "missing.fap"
      one_line
    done
    # Output: a file that cannot be created is 3.
    run 3 encode "$sample" -o "$tmp/no/such/folder/x.fapx"
    expect_err "x.fapx: cannot create output file"
    "$fapx" encode "$sample" -o "$tmp/s.fapx" 2>/dev/null || fail "encode failed"
    run 3 decode "$tmp/s.fapx" -o "$tmp/no/such/folder/x.fap"
    # Usage: a bad option value is 2.
    run 2 render "$sample" -o "$tmp/x.y4m" --size 12
    expect_err "--size: expected WIDTHxHEIGHT"
    # The README's table is the program's table.
    "$fapx" --generate exit-codes >"$tmp/table" || fail "--generate exit-codes failed"
    while IFS= read -r line; do
      grep -qF -- "$line" "$src/README.md" || fail "README lacks the exit-code row: $line"
    done <"$tmp/table"
    ;;
  needs)
    run 2 encode "$sample" -o "$tmp/x.fapx" --lambda 0.1
    expect_err "--lambda requires --patterns-only"
    one_line
    run 2 encode "$sample" -o "$tmp/x.fapx" --packet-beam 4
    expect_err "--packet-beam requires --patterns-only"
    run 0 encode "$sample" -o "$tmp/x.fapx" --patterns-only --lambda 0.1
    run 2 synth -r corner_lip -p 1 --from 20 -o "$tmp/s.fap"
    expect_err "--from requires --sweep"
    run 2 synth -r corner_lip --faces default -o "$tmp/s.fap"
    expect_err "--faces requires --grid"
    run 2 play "$sample" --screenshot-file "$tmp/shot.png"
    expect_err "--screenshot-file requires --screenshot-at"
    ;;
  json_hash)
    "$fapx" encode "$sample" -o "$tmp/s.fapx" 2>/dev/null || fail "encode failed"
    run 0 stats "$tmp/s.fapx" --json
    hash="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["codebook_hash"])' "$tmp/out")"
    [[ "$hash" =~ ^[0-9a-f]{16}$ ]] || fail "codebook_hash is not 16 hex digits: $hash"
    run 0 --version
    [[ "$out" == *"default codebook: $hash"* ]] || fail "--version does not name the hash $hash: $out"
    ;;
  help_defaults)
    run 0 help encode
    expect_out "--quant INT:INT in \[0 - 31\]=1|--quant [A-Z:]+[^ ]*=1"
    expect_out "--codec TEXT:\{fapx,mpeg4\}=fapx"
    run 0 help play
    [[ "$out" != *"{false}"* ]] || fail "play --help shows a {false}: $out"
    expect_out "--no-overlay"
    expect_out "--speed FLOAT=1"
    run 0 help compare
    expect_out "--quant INT=\[1,2,4,8,16\]"
    [[ "$out" != *"=[]"* ]] || fail "compare --help shows an empty list as a default: $out"
    ;;
  render_outputs)
    run 0 render "$sample" --frames 10 -o "$tmp/face.png" -q
    [[ "$(head -c 8 "$tmp/face.png" | od -An -tx1 | tr -d ' ')" == 89504e470d0a1a0a ]] ||
      fail "face.png is not a PNG"
    run 2 render "$sample" -o "$tmp/all.png" -q
    expect_err "one .png holds one frame"
    [[ ! -e "$tmp/all.png" ]] || fail "a refused render wrote all.png"
    run 0 render "$sample" --frames 0:3 -o "$tmp/new/folder" -q
    for f in frame_00000.png frame_00001.png frame_00002.png; do
      [[ -f "$tmp/new/folder/$f" ]] || fail "the folder render did not write $f"
    done
    run 2 render "$sample" -o "$tmp/out.mp4" -q
    expect_err "render cannot write .mp4 files; it writes a .y4m video"
    one_line
    ;;
  version)
    run 0 --version
    expect_out "^fapx [0-9]+\.[0-9]+\.[0-9]+"
    expect_out "\.fapx bitstream: writes [0-9]+\.0( to [0-9]+\.[0-9]+)? \(each stream the lowest that holds what it uses\), reads [0-9]+\.0( to [0-9]+\.[0-9]+)?"
    # The newest version written is the one a visually bounded patterns-only stream has.
    "$fapx" encode "$sample" --patterns-only -o "$tmp/s.fapx" 2>/dev/null || fail "encode failed"
    written="$("$fapx" stats "$tmp/s.fapx" --json |
      python3 -c 'import json,sys; print(json.load(sys.stdin)["version"])')"
    expect_out "writes [0-9]+\.0 to $written "
    ;;
  info_directory)
    run 1 info "$src/samples"
    expect_err "samples: is a directory, expected a .fap file"
    one_line
    run 1 stats "$src/samples"
    expect_err "samples: is a directory"
    ;;
  generate)
    run 0 --generate man encode
    expect_out "^\.TH FAPX\\\\-ENCODE 1"
    plain="${out//\\/}"  # roff escapes every hyphen: \-\-quant
    for opt in quant max-error patterns-only lambda packet-beam codebook embed-codebook intra codec; do
      [[ "$plain" == *".B --$opt"* ]] || fail "the encode man page lacks --$opt"
    done
    [[ "$plain" == *"(default: 1)"* ]] || fail "the encode man page shows no default Q"
    expect_out "\.SH EXIT STATUS"
    run 0 --generate man-dir "$tmp/man"
    for verb in info import learn synth encode decode stats compare play render; do
      [[ -s "$tmp/man/fapx-$verb.1" ]] || fail "no man page for $verb"
    done
    [[ -s "$tmp/man/fapx.1" ]] || fail "no fapx.1"
    run 2 --generate man encdoe
    expect_err "did you mean 'encode'"
    run 0 --generate bash-completion
    printf '%s\n' "$out" >"$tmp/completion.bash"
    bash -n "$tmp/completion.bash" || fail "the completion script does not parse"
    complete_words() {
      bash -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _fapx;
               printf "%s\n" "${COMPREPLY[@]}"' _ "$tmp/completion.bash" "$@"
    }
    [[ "$(complete_words fapx enc)" == encode ]] || fail "fapx enc<TAB>: $(complete_words fapx enc)"
    [[ "$(complete_words fapx encode x.fap --patt)" == --patterns-only ]] ||
      fail "fapx encode --patt<TAB>: $(complete_words fapx encode x.fap --patt)"
    [[ "$(complete_words fapx help ren)" == render ]] || fail "fapx help ren<TAB>"
    ;;
  *)
    fail "unknown case"
    ;;
esac
echo "ok: $case_name"
