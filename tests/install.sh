#!/bin/sh
# tests/install.sh BUILD: `make install` into a staging prefix, then build
# and run a program against it with pkg-config, statically and shared.
B=${1:-build}
prefix=$(pwd)/$B/stage
rm -rf "$prefix"
pass=0 fail=0
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*"; }
make -s B="$B" install PREFIX="$prefix" >/dev/null && ok || ko "make install"
for f in lib/libstickslip.a lib/libstickslip.so include/stickslip/stickslip.h \
         lib/pkgconfig/stickslip.pc bin/stickslip share/man/man1/stickslip.1; do
    [ -e "$prefix/$f" ] && ok || ko "missing $f"
done
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
cc ${SAN:-} $(pkg-config --cflags stickslip) tests/install_consumer.c -o "$B/consumer" \
    $(pkg-config --libs stickslip) -Wl,-rpath,"$prefix/lib" && ok || ko "link shared"
"$B/consumer" >/dev/null && ok || ko "run shared"
cc ${SAN:-} $(pkg-config --cflags stickslip) tests/install_consumer.c -o "$B/consumer-static" \
    "$prefix/lib/libstickslip.a" $(pkg-config --libs-only-l --static stickslip | sed 's/-lstickslip//') \
    && ok || ko "link static"
"$B/consumer-static" >/dev/null && ok || ko "run static"
"$prefix/bin/stickslip" --version >/dev/null && ok || ko "installed CLI"
echo "install: $pass passed, $fail failed"
[ "$fail" = 0 ]
