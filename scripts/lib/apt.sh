# Sourced by the setup scripts: apt-get that never takes a package away.
# The caller defines die and sets apt_log (where apt's output goes).

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
updated=0
apt_run() { # apt-get "$@" quietly; on failure show its output
  if ! DEBIAN_FRONTEND=noninteractive $SUDO apt-get -q "$@" >"$apt_log" 2>&1; then
    tail -n 20 "$apt_log" >&2
    die "apt-get $* failed (full output in $apt_log)"
  fi
}
apt_update_once() { # a fresh machine's package lists may be missing or old
  [ "$updated" -eq 1 ] && return 0
  say "apt-get update"
  apt_run update
  updated=1
}
missing_pkgs() { # prints those of "$@" that dpkg does not have installed
  local -A have=()
  local st name p
  while read -r st name; do
    if [ "$st" = ii ]; then have[$name]=1; fi
  done < <(dpkg-query -W -f='${db:Status-Abbrev} ${Package}\n' "$@" 2>/dev/null || true)
  for p; do [ -n "${have[$p]:-}" ] || echo "$p"; done
}
install_pkgs() { # installs those of "$@" that are missing, removing nothing
  local need
  need=$(missing_pkgs "$@")
  [ -z "$need" ] && return 0
  apt_update_once
  say "apt-get install" $need
  # shellcheck disable=SC2086
  apt_run install -y --no-install-recommends --no-remove $need
  need=$(missing_pkgs "$@")
  [ -z "$need" ] || die "still not installed after apt-get install:" $need
}
download_debs() { # DIR PKG...: the packages' .debs into DIR (all or nothing)
  local dir=$1
  shift
  apt_update_once
  say "apt-get download $*"
  rm -rf "$dir.tmp" "$dir"
  mkdir -p "$dir.tmp"
  # As root, apt downloads as user _apt, who may not write here.
  (cd "$dir.tmp" && apt_run -o APT::Sandbox::User=root download "$@")
  mv "$dir.tmp" "$dir"
}
