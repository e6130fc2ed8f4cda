#!/usr/bin/env bash
# A CA and certificates for the examples: `certs/` with ca.pem, and store, learner and guest
# certificates (their common names are the identities `store.json5`'s access control names).
# The store's certificate is for HOST (default localhost and 127.0.0.1). Needs openssl.
set -euo pipefail
host="${1:-localhost}"
mkdir -p certs && cd certs
openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 30 \
  -keyout ca.key -out ca.pem -subj "/CN=skillbus lab CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" 2>/dev/null
for who in store learner guest; do
  openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout "$who.key" \
    -out "$who.csr" -subj "/CN=$who" 2>/dev/null
  if [ "$host" = localhost ]; then san="DNS:localhost,IP:127.0.0.1"; else san="DNS:$host"; fi
  case "$host" in *[!0-9.]*) ;; *) san="IP:$host";; esac
  printf 'subjectAltName=%s\nextendedKeyUsage=serverAuth,clientAuth\n' "$san" > "$who.ext"
  openssl x509 -req -in "$who.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -days 30 \
    -extfile "$who.ext" -out "$who.pem" 2>/dev/null
  rm "$who.csr" "$who.ext"
done
echo "wrote $(pwd): ca.pem, store.pem, learner.pem, guest.pem and their keys"
