#!/usr/bin/env bash
# The install tree, the CMake package, sam.pc and the Debian package (issue 13), for ctest
# (tests/install/CMakeLists.txt). One step per call:
#   install_test.sh prefix   BUILD PREFIX         cmake --install BUILD --strip into PREFIX (fresh;
#                                                 stripped: 25 MB, not 700 MB of debug information)
#   install_test.sh consumer SOURCE PREFIX WORK   tests/install/consumer against PREFIX: CMake
#                                                 (find_package(Sam), Sam::io, no LibTorch, GDAL
#                                                 or libosmium found), then sam.pc
#   install_test.sh tools    SOURCE PREFIX        PREFIX's bin/ and share/ copied outside the build
#                                                 tree: sam-read --type sketch reads with the
#                                                 installed models, and only with them; sam-nav
#                                                 run finds its GLN there
#   install_test.sh deb      BUILD SOURCE WORK VERSION
#                                                 cpack -G DEB: contents, control fields,
#                                                 Depends installed here; unpacked, sam-read runs
#                                                 with the packaged models
# $CMAKE and $CPACK name the programs (ctest passes the ones that configured the build).
set -euo pipefail
CMAKE=${CMAKE:-cmake}
CPACK=${CPACK:-cpack}
fail() { echo "install_test: FAIL: $*" >&2; exit 1; }
need_file() { [ -f "$1" ] || fail "missing $1"; }

# sam-read on the bundled example with the installed tree at $1 (bin/sam-read, its models in
# $1/share/sam/models); stderr to $2; more sam-read options after. SAM_MODEL_DIR unset: the models
# must come from $1. By default a sketch reads through sketch_road.pt (kept: the example's mask
# holds the destinations' roads); --road-model none reads with sketch_node.pt and sketch_edge.pt.
read_example() {
  local tree=$1 err=$2
  shift 2
  env -u SAM_MODEL_DIR "$tree/bin/sam-read" -v --type sketch --threads 1 "$source/examples/cross/cross.png" \
    --destinations "$source/examples/cross/destinations.txt" -o "$err.graphml" --overwrite "$@" 2>"$err"
}

step=$1
shift
case $step in
prefix)
  build=$1 prefix=$2
  rm -rf "$prefix"
  "$CMAKE" --install "$build" --prefix "$prefix" --strip >/dev/null
  for f in include/sam/io/graphml.hpp include/sam/graph/sam.hpp include/sam/error.hpp lib/libsam_io.a lib/libsam_graph.a \
           lib/cmake/Sam/SamConfig.cmake lib/cmake/Sam/SamConfigVersion.cmake lib/cmake/Sam/SamTargets.cmake \
           lib/pkgconfig/sam.pc share/sam/models/README.md share/sam/models/gln_sls_aug.gln bin/sam-annotate bin/sam-nav; do
    need_file "$prefix/$f"
  done
  ;;
consumer)
  source=$1 prefix=$2 work=$3
  rm -rf "$work" && mkdir -p "$work"
  # A package that fails to find LibTorch, GDAL or libosmium must still give Sam::io.
  "$CMAKE" -S "$source/tests/install/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_DISABLE_FIND_PACKAGE_Torch=ON -DCMAKE_DISABLE_FIND_PACKAGE_GDAL=ON -DCMAKE_DISABLE_FIND_PACKAGE_Osmium=ON \
    >"$work/configure.log" 2>&1 || { cat "$work/configure.log" >&2; fail "the consumer project did not configure"; }
  "$CMAKE" --build "$work/build" >"$work/build.log" 2>&1 || { cat "$work/build.log" >&2; fail "the consumer did not build"; }
  out=$("$work/build/sam_consumer" "$source/examples/cross/cross_graph.json" "$source/examples/cross/cross.png" "$work/cmake.graphml")
  echo "CMake consumer: $out" >&2
  [[ $out == *" nodes, "*" edges, 0 errors" ]] || fail "the CMake consumer printed '$out'"
  grep -q "<graphml" "$work/cmake.graphml" || fail "the CMake consumer wrote no GraphML"
  # The same program from sam.pc alone.
  flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs sam) || fail "pkg-config sam failed"
  # shellcheck disable=SC2086
  ${CXX:-c++} -O1 "$source/tests/install/consumer/main.cpp" -o "$work/sam_consumer_pc" $flags \
    || fail "the consumer did not build from sam.pc ($flags)"
  out_pc=$("$work/sam_consumer_pc" "$source/examples/cross/cross_graph.json" "$source/examples/cross/cross.png" "$work/pc.graphml")
  [ "$out_pc" = "$out" ] || fail "the pkg-config consumer printed '$out_pc', the CMake one '$out'"
  cmp -s "$work/cmake.graphml" "$work/pc.graphml" || fail "the two consumers wrote different GraphML"
  ;;
tools)
  source=$1 prefix=$2
  # Outside the build tree, where an installed tool has no source tree to fall back on.
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/sam-install-test.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  cp -a "$prefix/bin" "$prefix/share" "$tmp/"
  read_example "$tmp" "$tmp/road.err" || { cat "$tmp/road.err" >&2; fail "installed sam-read failed"; }
  grep -qF "bundled road model $tmp/share/sam/models/sketch_road.pt" "$tmp/road.err" \
    || { cat "$tmp/road.err" >&2; fail "sam-read did not log the installed road model"; }
  grep -q "<node " "$tmp/road.err.graphml" || fail "sam-read wrote no nodes"
  read_example "$tmp" "$tmp/read.err" --road-model none || { cat "$tmp/read.err" >&2; fail "installed sam-read failed"; }
  grep -qF "bundled node model $tmp/share/sam/models/sketch_node.pt" "$tmp/read.err" \
    || { cat "$tmp/read.err" >&2; fail "sam-read did not log the installed node model"; }
  grep -qF "bundled edge model $tmp/share/sam/models/sketch_edge.pt" "$tmp/read.err" \
    || { cat "$tmp/read.err" >&2; fail "sam-read did not log the installed edge model"; }
  grep -q "<node " "$tmp/read.err.graphml" || fail "sam-read wrote no nodes"
  # sam-nav's GLN the same way (the example's annotation as the SAM, no frames).
  "$tmp/bin/sam-annotate" import "$source/examples/cross/cross_graph.json" -o "$tmp/cross.graphml" 2>"$tmp/import.err" \
    || { cat "$tmp/import.err" >&2; fail "installed sam-annotate import failed"; }
  env -u SAM_MODEL_DIR "$tmp/bin/sam-nav" -v run --sam "$tmp/cross.graphml" --from n0 --goal n1 </dev/null >/dev/null \
    2>"$tmp/nav.err" || { cat "$tmp/nav.err" >&2; fail "installed sam-nav run failed"; }
  grep -qF "bundled model $tmp/share/sam/models/gln_sls_aug.gln" "$tmp/nav.err" \
    || { cat "$tmp/nav.err" >&2; fail "sam-nav did not log the installed GLN"; }
  # Without its models it says where it looked, and that is not the source tree.
  mv "$tmp/share/sam/models" "$tmp/models"
  rc=0
  read_example "$tmp" "$tmp/none.err" || rc=$?
  [ $rc -eq 1 ] || { cat "$tmp/none.err" >&2; fail "sam-read without models: exit $rc, not 1"; }
  grep -qF "no bundled model sketch_road.pt (looked in $tmp/share/sam/models; \$SAM_MODEL_DIR is not set); give --road-model" \
    "$tmp/none.err" || { cat "$tmp/none.err" >&2; fail "sam-read without models: not the expected message"; }
  # $SAM_MODEL_DIR first.
  SAM_MODEL_DIR="$tmp/models" "$tmp/bin/sam-read" -v --type sketch --stage nodes --threads 1 "$source/examples/cross/cross.png" \
    -o "$tmp/env.graphml" 2>"$tmp/env.err" || { cat "$tmp/env.err" >&2; fail "sam-read with \$SAM_MODEL_DIR failed"; }
  grep -qF "bundled node model $tmp/models/sketch_node.pt" "$tmp/env.err" \
    || { cat "$tmp/env.err" >&2; fail "sam-read did not take \$SAM_MODEL_DIR"; }
  ;;
deb)
  build=$1 source=$2 work=$3 version=$4
  rm -rf "$work" && mkdir -p "$work"
  start=$SECONDS
  "$CPACK" -G DEB --config "$build/CPackConfig.cmake" -B "$work" >"$work/cpack.log" 2>&1 \
    || { cat "$work/cpack.log" >&2; fail "cpack -G DEB failed"; }
  deb=$work/sam_${version}_amd64.deb
  need_file "$deb"
  echo "cpack: $((SECONDS - start)) s, $(du -h "$deb" | cut -f1) $deb" >&2
  dpkg-deb -c "$deb" | awk '{print $NF}' >"$work/contents"
  for f in ./usr/bin/sam-read ./usr/bin/sam-nav ./usr/bin/sam-annotate ./usr/share/sam/models/sketch_node.pt ./usr/share/sam/models/sketch_road.pt \
           ./usr/share/sam/models/gln_sls_aug.gln ./usr/include/sam/io/graphml.hpp ./usr/lib/libsam_io.a \
           ./usr/lib/cmake/Sam/SamConfig.cmake ./usr/lib/cmake/Sam/SamTorchTargets.cmake ./usr/lib/pkgconfig/sam.pc; do
    grep -qxF "$f" "$work/contents" || fail "$deb lacks $f"
  done
  [ "$(dpkg-deb -f "$deb" Package)" = sam ] || fail "Package is not sam"
  [ "$(dpkg-deb -f "$deb" Section)" = science ] || fail "Section is not science"
  [ -n "$(dpkg-deb -f "$deb" Maintainer)" ] || fail "no Maintainer"
  [ -n "$(dpkg-deb -f "$deb" Description)" ] || fail "no Description"
  depends=$(dpkg-deb -f "$deb" Depends)
  echo "Depends: $depends" >&2
  for p in libc6 libstdc++6 libtorch1.13 libopencv-core406 libgdal32 libjemalloc2; do
    [[ ", $depends," == *", $p "* || ", $depends," == *", $p,"* ]] || fail "Depends lacks $p: $depends"
  done
  # Every dependency is a Debian package installed here at a version it allows: what apt needs.
  IFS=',' read -ra groups <<<"$depends"
  for group in "${groups[@]}"; do
    ok=0
    IFS='|' read -ra alts <<<"$group"
    for alt in "${alts[@]}"; do
      read -r name op ver <<<"$(echo "$alt" | sed -E 's/[()]/ /g')"
      have=$(dpkg-query -W -f='${Version}' "$name" 2>/dev/null) || continue
      [ -n "$have" ] || continue
      if [ -z "${op:-}" ] || dpkg --compare-versions "$have" "$op" "$ver"; then ok=1; fi
    done
    [ $ok -eq 1 ] || fail "dependency '$group' is not installed here"
  done
  # Unpacked into a scratch root, the packaged sam-read reads with the packaged models.
  dpkg-deb -x "$deb" "$work/root"
  read_example "$work/root/usr" "$work/read.err" || { cat "$work/read.err" >&2; fail "the packaged sam-read failed"; }
  grep -qF "bundled road model $work/root/usr/share/sam/models/sketch_road.pt" "$work/read.err" \
    || { cat "$work/read.err" >&2; fail "the packaged sam-read did not log its packaged model"; }
  ;;
*)
  echo "usage: install_test.sh prefix|consumer|tools|deb ..." >&2
  exit 2
  ;;
esac
echo "install_test: $step ok" >&2
