#!/usr/bin/python3
"""What a capture says in clear: the security tests' eye (tests/security_test.sh).

usage: clear_text_scan.py FILE --words w1,w2.. [--substrings s1,..] [--expect t1,..]

FILE is a pcap capture (or any file, taken as one packet). From each packet it takes the text an
RTPS message can carry in clear: CDR strings (a 4-byte little-endian length, printable bytes, a
NUL: participant names, properties, identity tokens), long printable runs (XML permissions, PEM,
S/MIME), the subjects and issuers of every certificate found (PEM, and those inside an S/MIME
signature), decoded with openssl. Ids are matched as whole alphanumeric tokens of that text, never
as bytes: ciphertext and GUIDs hold two-byte sequences like "d1" by chance, a text token "d1" they
do not. Prints a summary line, one "found WORD in 'TEXT'" line per leak (first 5 per word), and
"present TOKEN" for each --expect token seen (to show the capture was read).
"""
import base64
import re
import struct
import subprocess
import sys

MIN_RUN = 24
PEM = re.compile(rb"-----BEGIN CERTIFICATE-----([A-Za-z0-9+/=\r\n]+)-----END CERTIFICATE-----")
SMIME = re.compile(rb'filename="?smime\.p7s"?\r?\n\r?\n([A-Za-z0-9+/=\r\n]+)')
BASE64_LINE = re.compile(r"^[A-Za-z0-9+/=]{40,}$")


def packets(data):
    """The records of a pcap file (any link type), or the whole file."""
    if len(data) < 24 or data[:4] not in (b"\xd4\xc3\xb2\xa1", b"\x4d\x3c\xb2\xa1"):
        return [data]
    out, at = [], 24
    while at + 16 <= len(data):
        length = struct.unpack_from("<I", data, at + 8)[0]
        out.append(data[at + 16:at + 16 + length])
        at += 16 + length
    return out


def protected(packet):
    """Whether the RTPS message in `packet` is wrapped whole (SRTPS_PREFIX after any INFO_*)."""
    at = packet.find(b"RTPS")
    if at < 0:
        return None
    at += 20
    while at + 4 <= len(packet):
        kind, flags = packet[at], packet[at + 1]
        length = struct.unpack_from("<H" if flags & 1 else ">H", packet, at + 2)[0]
        if kind in (0x09, 0x0C, 0x0E):  # INFO_TS, INFO_SRC, INFO_DST
            at += 4 + length
            continue
        return kind == 0x33
    return False


TEXT_TO_NUL = re.compile(rb"[\x20-\x7e\t\n\r]+\x00")
RUN = re.compile(rb"[\x20-\x7e\t\n\r]{%d,}" % MIN_RUN)


def cdr_strings(packet):
    """Printable text ended by a NUL, right after its own length (4 bytes, little endian)."""
    for match in TEXT_TO_NUL.finditer(packet):
        end = match.end()
        for at in range(max(match.start(), 4), end - 2):  # the length's bytes may be printable too
            if struct.unpack_from("<I", packet, at - 4)[0] == end - at:
                yield packet[at:end - 1].decode("ascii")
                break


def runs(packet):
    for match in RUN.finditer(packet):
        yield match.group().decode("ascii")


def openssl_text(der, kind):
    args = ["openssl", "x509", "-inform", "DER", "-noout", "-subject", "-issuer"] if kind == "x509" else \
           ["openssl", "pkcs7", "-inform", "DER", "-print_certs", "-noout"]
    done = subprocess.run(args, input=der, capture_output=True)
    return done.stdout.decode("utf-8", "replace") if done.returncode == 0 else ""


def main():
    args = sys.argv[1:]
    path = args.pop(0)
    options = {"--words": "", "--substrings": "", "--expect": ""}
    while len(args) >= 2:
        name, value = args.pop(0), args.pop(0)
        options[name] = value
    words = {w.lower() for w in options["--words"].split(",") if w}
    substrings = [s.lower() for s in options["--substrings"].split(",") if s]
    expect = [t for t in options["--expect"].split(",") if t]
    with open(path, "rb") as f:
        data = f.read()
    found, present, texts = {}, set(), set()
    certificates, permissions = set(), 0
    counts = {"packets": 0, "rtps": 0, "protected": 0}
    for packet in packets(data):
        counts["packets"] += 1
        state = protected(packet)
        counts["rtps"] += state is not None
        counts["protected"] += bool(state)
        permissions += packet.count(b"<permissions>")
        texts.update(cdr_strings(packet))
        texts.update(runs(packet))
        for match in PEM.finditer(packet):
            certificates.add(match.group(1))
        for match in SMIME.finditer(packet):
            certificates.add(b"p7:" + match.group(1))
    for body in certificates:
        kind = "pkcs7" if body.startswith(b"p7:") else "x509"
        try:
            der = base64.b64decode(re.sub(rb"\s", b"", body[3:] if kind == "pkcs7" else body))
        except ValueError:
            continue
        texts.add(openssl_text(der, kind))
    for text in texts:
        lowered = text.lower()
        # Base64 lines are decoded above (certificates); as text they are noise.
        tokens = [t for line in lowered.splitlines() if not BASE64_LINE.match(line.strip())
                  for t in re.findall(r"[a-z0-9]+", line)]
        hits = [w for w in words if w in tokens] + [s for s in substrings if s in lowered]
        for hit in hits:
            found.setdefault(hit, []).append(text.strip()[:120])
        present.update(t for t in expect if t in lowered)
    print(f"summary packets={counts['packets']} rtps={counts['rtps']} protected={counts['protected']} "
          f"texts={len(texts)} certificates={len(certificates)} permissions={permissions} bytes={len(data)}")
    for word in sorted(found):
        for text in sorted(set(found[word]))[:5]:
            print(f"found {word} in {text!r}")
    for token in sorted(present):
        print(f"present {token}")


if __name__ == "__main__":
    main()
