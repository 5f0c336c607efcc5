#!/usr/bin/env python3
"""Writes hil/dbc/lunar_hil_fd.dbc, the CAN FD variant of the message set, from hil/dbc/lunar_hil.dbc.

The FD variant (hil/can/include/lunar/hil/e2e.hpp) carries the same messages, ids and signals in
12-byte FD frames with the bit-rate switch on: the CRC becomes a CRC-16 in bytes 0..1 and every
other signal moves 8 bits up; bytes 9..11 are reserved. Run it after changing lunar_hil.dbc; the
DBC agreement test (tests/hil/dbc) reads both files with a third-party parser and compares each
with the codec, so a stale FD file fails CI.

usage: make_fd_dbc.py [CLASSIC_DBC [FD_DBC]]
"""
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
CRC16_COMMENT = ("E2E CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xor-out 0) over the data id "
                 "(0x1000 + CAN id, low byte first) and bytes 2..11. uint16, LSB 1, range 0..65535.")
BUS_COMMENT = ("Lunar descent HIL bench: the CAN FD variant of the message set between the bench "
               "(lunar-can-bridge --fd) and a guidance board. CAN FD with bit-rate switch, 1 Mbit/s arbitration, "
               "5 Mbit/s data, 11-bit ids, 12-byte frames, Intel signals. The messages and signals of "
               "lunar_hil.dbc, each 8 bits later; every frame starts with an E2E header: CRC-16 (bytes 0..1), "
               "Counter (byte 2 bits 0..3), a tag nibble (byte 2 bits 4..7); bytes 9..11 are reserved (sent 0, "
               "covered by the CRC). Generated from lunar_hil.dbc by make_fd_dbc.py; the codec (hil/can, "
               "WireFormat::kFd) follows this file and a test keeps the two equal.")
VFRAME_FORMATS = ['"StandardCAN"', '"ExtendedCAN"'] + [f'"reserved{i}"' for i in range(2, 14)] + [
    '"StandardCAN_FD"', '"ExtendedCAN_FD"']


def convert(text: str) -> str:
    out = []
    ids = []
    for line in text.splitlines():
        if line.startswith("VERSION "):
            line = 'VERSION "lunar_hil_fd 1.0"'
        elif line.startswith("BO_ "):
            m = re.fullmatch(r"BO_ (\d+) (\w+): 8 (\w+)", line)
            if not m:
                sys.exit(f"make_fd_dbc: unexpected message line: {line}")
            ids.append(m.group(1))
            line = f"BO_ {m.group(1)} {m.group(2)}: 12 {m.group(3)}"
        elif line.startswith(" SG_ CRC : "):
            if not line.startswith(" SG_ CRC : 0|8@1+ (1,0) [0|255] "):
                sys.exit(f"make_fd_dbc: unexpected CRC signal: {line}")
            line = line.replace("0|8@1+ (1,0) [0|255]", "0|16@1+ (1,0) [0|65535]")
        elif line.startswith(" SG_ "):
            m = re.fullmatch(r"( SG_ \w+ (?:M |m\d+ )?: )(\d+)(\|.*)", line)
            if not m:
                sys.exit(f"make_fd_dbc: unexpected signal line: {line}")
            line = f"{m.group(1)}{int(m.group(2)) + 8}{m.group(3)}"
        elif line.startswith('CM_ "'):
            line = f'CM_ "{BUS_COMMENT}";'
        elif re.match(r"CM_ SG_ \d+ CRC ", line):
            line = re.sub(r'CM_ SG_ (\d+) CRC ".*";', lambda m: f'CM_ SG_ {m.group(1)} CRC "{CRC16_COMMENT}";', line)
        elif line == 'BA_DEF_ BO_ "GenMsgCycleTime" INT 0 65535;':
            out.append(line)
            out.append(f'BA_DEF_ BO_ "VFrameFormat" ENUM {",".join(VFRAME_FORMATS)};')
            out.append('BA_DEF_ BO_ "CANFD_BRS" ENUM "0","1";')
            out.append('BA_DEF_ "BaudrateCANFD" INT 0 16000000;')
            continue
        elif line == 'BA_DEF_DEF_ "GenMsgCycleTime" 0;':
            out.append(line)
            out.append('BA_DEF_DEF_ "VFrameFormat" "StandardCAN";')
            out.append('BA_DEF_DEF_ "CANFD_BRS" "1";')
            out.append('BA_DEF_DEF_ "BaudrateCANFD" 5000000;')
            continue
        elif line == 'BA_ "BusType" "CAN";':
            line = 'BA_ "BusType" "CAN FD";'
        elif line == 'BA_ "Baudrate" 1000000;':
            out.append(line)
            out.append('BA_ "BaudrateCANFD" 5000000;')
            for i in ids:
                out.append(f'BA_ "VFrameFormat" BO_ {i} 14;')
                out.append(f'BA_ "CANFD_BRS" BO_ {i} 1;')
            continue
        out.append(line)
    result = "\n".join(out) + "\n"
    for needle in ('"BusType" "CAN FD"', '"VFrameFormat" BO_', 'BA_DEF_ BO_ "VFrameFormat"', 'BA_DEF_DEF_ "CANFD_BRS"'):
        if needle not in result:
            sys.exit(f"make_fd_dbc: the classic DBC has changed shape: {needle} was not written")
    return result


def main() -> None:
    src = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "lunar_hil.dbc"
    dst = Path(sys.argv[2]) if len(sys.argv) > 2 else HERE / "lunar_hil_fd.dbc"
    dst.write_text(convert(src.read_text()))
    print(f"make_fd_dbc: wrote {dst}")


if __name__ == "__main__":
    main()
