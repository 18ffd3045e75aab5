#!/usr/bin/env python3
"""Writes the device-log corpus of tests/data/nmea: small logs in the style of real receivers,
INS units and a TruPulse laser, one class of trouble or more each (docs/user-guide.md, "Device
logs"), and corpus.json: for every log the options it is read with, the verdict of every line,
the counts, the messages expected on stderr and the truth of every shot.

Every line here is written for this corpus, with its checksum computed. The truth is what was
written: positions from the printed digits, heights as altitude + separation, an empty
separation filled from EGM96's grid read here (egm96_15.gtx, bilinear), independently of PROJ.

Verdicts of a line (the kinds it holds, in this order, `kind*N` for several):
  blank      empty or a comment
  noise      bytes outside any sentence (a binary frame, text, JSON)
  ok         a sentence tnav reads, read without an issue
  unknown    a well-formed sentence tnav does not read
  checksum   a sentence without its checksum or with a wrong one
  malformed  a sentence that breaks its own format
  rejected   the laser shot of the line was rejected

Run it from anywhere: python3 tests/data/nmea/make_corpus.py (it rewrites the corpus).
"""

import calendar
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
GRID = "/usr/share/proj/egm96_15.gtx"
ORDER = ["noise", "ok", "unknown", "checksum", "malformed", "rejected"]


def xor(body):
    v = 0
    for c in body.encode("latin-1"):
        v ^= c
    return v


def s(body, lead="$", lower=False):
    """A sentence with its checksum."""
    return f"{lead}{body}*{xor(body):02{'x' if lower else 'X'}}"


class Egm96:
    def __init__(self, path):
        with open(path, "rb") as f:
            data = f.read()
        self.lat0, self.lon0, self.dlat, self.dlon, self.rows, self.cols = struct.unpack(">4d2i", data[:40])
        self.values = struct.unpack(f">{self.rows * self.cols}f", data[40:40 + 4 * self.rows * self.cols])

    def at(self, r, c):
        return self.values[r * self.cols + c % self.cols]

    def separation(self, lat, lon):
        y = (lat - self.lat0) / self.dlat
        x = ((lon - self.lon0) % 360.0) / self.dlon
        r, c = min(int(math.floor(y)), self.rows - 2), int(math.floor(x))
        fy, fx = y - r, x - c
        return ((1 - fy) * ((1 - fx) * self.at(r, c) + fx * self.at(r, c + 1))
                + fy * ((1 - fx) * self.at(r + 1, c) + fx * self.at(r + 1, c + 1)))


EGM96 = Egm96(GRID)


def dm(value, lat):
    """ddmm.mmmmmmm / dddmm.mmmmmmm and its hemisphere; the value the digits give."""
    a = abs(value)
    d = int(a)
    m = round((a - d) * 60, 7)
    if m >= 60:
        d, m = d + 1, 0.0
    text = f"{d:02d}{m:010.7f}" if lat else f"{d:03d}{m:010.7f}"
    back = (d + float(f"{m:.7f}") / 60) * (1 if value >= 0 else -1)
    hemi = ("N" if value >= 0 else "S") if lat else ("E" if value >= 0 else "W")
    return text, hemi, back


def hms(t):
    t = t % 86400
    h, rem = divmod(t, 3600)
    m, sec = divmod(rem, 60)
    return f"{int(h):02d}{int(m):02d}{sec:05.2f}"


def ddmmyy(day):
    y, mo, d = day
    return f"{d:02d}{mo:02d}{y % 100:02d}"


def epoch(day):
    return calendar.timegm((day[0], day[1], day[2], 0, 0, 0))


class Log:
    """One log: its lines (bytes, verdict), its options, its shots' truth, the messages expected."""

    def __init__(self, name, title, day=(2026, 12, 14), options=None, eol="\r\n"):
        self.name, self.title, self.day = name, title, day
        self.options = options or {}
        self.eol = eol
        self.lines = []
        self.shots = []
        self.messages = []
        self.fix = None       # the last fix written: (t, lat, lon, h, quality, separation, from_geoid)
        self.clock = None
        self.attitude = None  # (t, heading, pitch) of the last PASHR
        self.numbered = 0
        self.current = None   # PTNAV name

    def raw(self, text, verdict):
        data = text.encode("latin-1") if isinstance(text, str) else text
        assert b"\r" not in data and b"\n" not in data, (self.name, data)
        self.lines.append((data, verdict))

    def comment(self, text):
        self.raw("# " + text, "blank")

    def tick(self, t):
        self.clock = t if self.clock is None else max(self.clock, t)

    def gga(self, t, lat, lon, alt, sep=13.0, q=4, sats=14, hdop="0.8", talker="GN", altunit="M", sepunit="M",
            verdict="ok", used=True, tail="1.2,0000", prefix=""):
        la, ns, lat_v = dm(lat, True)
        lo, ew, lon_v = dm(lon, False)
        sep_text = "" if sep is None else f"{sep:.3f}"
        body = f"{talker}GGA,{hms(t)},{la},{ns},{lo},{ew},{q},{sats:02d},{hdop},{alt:.3f},{altunit},{sep_text},{sepunit},{tail}"
        self.raw(prefix + s(body), verdict)
        self.tick(t)
        if used:
            alt_v = float(f"{alt:.3f}")
            if sep is None:
                n, from_geoid = EGM96.separation(lat_v, lon_v), True
            else:
                n, from_geoid = float(sep_text), False
            self.fix = (t, lat_v, lon_v, alt_v + n, q, n, from_geoid)
        return body

    def rmc(self, t, lat, lon, day=None, talker="GN", verdict="ok"):
        la, ns, _ = dm(lat, True)
        lo, ew, _ = dm(lon, False)
        self.raw(s(f"{talker}RMC,{hms(t)},A,{la},{ns},{lo},{ew},0.02,,{ddmmyy(day or self.day)},,,D"), verdict)
        self.tick(t)

    def gst(self, t, talker="GN"):
        self.raw(s(f"{talker}GST,{hms(t)},0.9,0.020,0.015,35.0,0.018,0.016,0.030"), "ok")
        self.tick(t)

    def pashr(self, t, heading, pitch, roll=0.3, verdict="ok"):
        self.raw(s(f"PASHR,{hms(t)},{heading:06.2f},T,{roll:+.2f},{pitch:+.2f},+0.00,0.010,0.010,0.050,2,1"), verdict)
        self.tick(t)
        self.attitude = (t, float(f"{heading:.2f}") % 360, float(f"{pitch:+.2f}"))

    def name(self, name):
        self.raw(s(f"PTNAV,TGT,{name},target"), "ok")
        self.current = name

    def pltit(self, az, inc, sd, unit="M", rejected=None, ins=False, verdict=None, trailing_comma=False):
        """A laser shot at the clock: az/inc None for an empty field (the INS's then)."""
        factor = {"M": 1.0, "F": 0.3048, "Y": 0.9144}[unit]
        inc_t = "" if inc is None else f"{inc:.2f}"
        az_t = "" if az is None else f"{az:.2f}"
        hd = sd * math.cos(math.radians(inc if inc is not None else 0))
        body = f"PLTIT,HV,{hd:.2f},{unit},{az_t},D,{inc_t},D,{sd:.2f},{unit}" + ("," if trailing_comma else "")
        if self.current is None:
            self.numbered += 1
            name = f"T{self.numbered}"
        else:
            name = self.current
        self.raw(s(body), verdict or ("ok rejected" if rejected else "ok"))
        if rejected:
            self.messages.append(f"{self.name}.nmea:{len(self.lines)}: shot of '{name}' rejected: {rejected}")
            return
        t, lat, lon, h, q, n, from_geoid = self.fix
        assert abs(t - self.clock) < 1e-9, (self.name, "the shot must be at a fix's time")
        heading = float(az_t) if az is not None and not ins else self.attitude[1]
        pitch = float(inc_t) if inc is not None and not ins else self.attitude[2]
        if az is None or ins or inc is None:
            assert abs(self.attitude[0] - self.clock) < 1e-9, (self.name, "the shot must be at a PASHR's time")
        base = self.options.get("date_epoch", epoch(self.day))
        self.shots.append({"line": len(self.lines), "name": name, "time": base + t, "lat": lat, "lon": lon, "h": h,
                           "heading": heading % 360, "pitch": pitch, "range": float(f"{sd:.2f}") * factor,
                           "fix_quality": q, "geoid_separation": n, "separation_from_geoid": from_geoid})

    def write(self):
        path = os.path.join(HERE, self.name + ".nmea")
        with open(path, "wb") as f:
            for data, _ in self.lines:
                f.write(data + self.eol.encode())
        counts = {k: 0 for k in ORDER}
        verdicts = []
        for _, verdict in self.lines:
            mine = {k: 0 for k in ORDER}
            for token in verdict.split():
                kind, _, n = token.partition("*")
                if kind != "blank":
                    mine[kind] += int(n or 1)
                    counts[kind] += int(n or 1)
            verdicts.append(" ".join(k if n == 1 else f"{k}*{n}" for k, n in mine.items() if n) or "blank")
        options = {k: v for k, v in self.options.items() if k != "date_epoch"}
        return {"log": self.name + ".nmea", "title": self.title, "options": options,
                "verdicts": verdicts, "lines": len(self.lines),
                "counts": {"sentences": counts["ok"], "shots": len(self.shots), "bad_checksum": counts["checksum"],
                           "malformed": counts["malformed"], "unknown": counts["unknown"],
                           "rejected": counts["rejected"], "noise": counts["noise"]},
                "messages": self.messages, "shots": self.shots}


def epoch_of(t0, lat, lon, alt, heading, pitch, log, sep=13.0, q=4, rmc=True, talker="GN", gst=True):
    """One epoch: GGA (+ RMC, GST) and PASHR at t0."""
    log.gga(t0, lat, lon, alt, sep=sep, q=q, talker=talker)
    if rmc:
        log.rmc(t0, lat, lon, talker=talker)
    if gst:
        log.gst(t0, talker=talker)
    log.pashr(t0, heading, pitch)


def survey(log, lat, lon, alt, t0=36000.0, epochs=4, sep=13.0, q=4, rmc=True, talker="GN", names=None,
           shot=None, gst=True):
    """Epochs one second apart; after each a laser shot (az, inc, sd) unless `shot` says None."""
    for k in range(epochs):
        t = t0 + k
        la = lat + k * 2e-6
        epoch_of(t, la, lon, alt + 0.01 * k, 40.0 + k, 1.5 - 0.1 * k, log, sep=sep, q=q, rmc=rmc, talker=talker,
                 gst=gst)
        if names:
            log.name(names[k % len(names)])
        a = (35.0 + 17 * k, 2.0 - 0.7 * k, 120.0 + 55 * k) if shot is None else shot(k)
        if a:
            log.pltit(*a)


def corpus():
    logs = []

    # 1. Empty GGA geoid separation.
    log = Log("oxts_pashr_empty_separation", "an OxTS-style GNSS/INS: 25 Hz PASHR, GGA with an empty separation",
              options={"attitude": "ins"})
    log.comment("GNSS/INS at 25 Hz; the GGA leaves the geoid separation empty")
    for k in range(3):
        t = 36000.0 + k
        log.gga(t, 45.0 + 1e-6 * k, 126.0, 186.447 + 0.02 * k, sep=None, q=4, talker="GP", tail="0.8,0000")
        log.rmc(t, 45.0, 126.0, talker="GP")
        for j in range(5):
            log.pashr(t + 0.04 * j, 30.0 + k + 0.1 * j, -0.5 + 0.01 * j)
            if j == 0:
                log.pltit(None, None, 250.0 + 40 * k, ins=True)
    log.messages.append("oxts_pashr_empty_separation.nmea:2: GGA geoid separation empty: the altitude is taken as "
                        "above mean sea level and the separation of EGM96 (egm96_15.gtx) added (13.553 m here)")
    logs.append(log)

    log = Log("unicore_empty_altitude_unit", "GGA with an empty altitude unit and an empty separation")
    log.comment("altitude unit empty beside a value: metres")
    for k in range(3):
        t = 7200.0 + k
        log.gga(t, 31.2304 + 1e-6 * k, 121.4737, 12.5, sep=None, altunit="", sepunit="", q=1, sats=21, hdop="0.6",
                tail=",")
        log.rmc(t, 31.2304, 121.4737)
        log.pashr(t, 200.0 + k, 3.0)
        log.pltit(210.0 + 3 * k, 3.5, 410.0 + k)
    logs.append(log)

    log = Log("quectel_empty_separation_south", "a southern-hemisphere receiver with an empty separation")
    survey(log, -33.8688, 151.2093, 58.2, sep=None, q=2, talker="GN")
    logs.append(log)

    log = Log("telit_empty_separation_west", "GPGGA ',M,,M,' west of Greenwich")
    survey(log, 40.4168, -3.7038, 657.0, sep=None, q=1, talker="GP")
    logs.append(log)

    log = Log("separation_given_is_kept", "a given separation is used as it is, even a negative one")
    survey(log, 8.5, 76.9, 20.0, sep=-101.25, q=4, talker="GN")
    logs.append(log)

    # 2. No RMC: --date.
    log = Log("gga_only_with_date", "GGA-only INS log read with --date", day=(2026, 7, 3),
              options={"date": "2026-07-03"})
    survey(log, 52.2053, 0.1218, 15.0, rmc=False)
    logs.append(log)

    log = Log("gga_only_without_date", "GGA-only log without --date: every shot says to give it")
    for k in range(3):
        log.gga(36000.0 + k, 48.8566, 2.3522, 35.0, sep=44.6)
        log.pashr(36000.0 + k, 90.0, 0.0)
        log.pltit(91.0, 0.5, 300.0, rejected="no date yet (the date comes from an RMC sentence with status A, or "
                                             "from gpsd's TPV reports; for a log without RMC give its date with "
                                             "--date YYYY-MM-DD to import or nmea2csv, or with the survey shell's "
                                             "'date YYYY-MM-DD' command)")
    logs.append(log)

    log = Log("date_given_then_rmc", "--date given, then an RMC with another date wins from where it comes",
              day=(2026, 12, 15), options={"date": "2026-12-14", "date_epoch": epoch((2026, 12, 14))})
    log.gga(36000.0, 45.0, 126.0, 190.0, sep=10.0)
    log.pashr(36000.0, 10.0, 1.0)
    log.pltit(12.0, 1.0, 100.0)
    log.rmc(36001.0, 45.0, 126.0)  # 15 December
    log.options["date_epoch"] = epoch((2026, 12, 15))
    log.gga(36001.0, 45.0, 126.0, 190.0, sep=10.0)
    log.pashr(36001.0, 10.0, 1.0)
    log.pltit(13.0, 1.0, 101.0)
    log.messages.append("date_given_then_rmc.nmea:4: the RMC's date 2026-12-15 is not the date given")
    logs.append(log)

    log = Log("gga_only_over_midnight", "GGA-only log over midnight with --date: the date rolls over",
              options={"date": "2026-12-14"})
    log.gga(86399.0, 45.0, 126.0, 190.0, sep=10.0)
    log.pashr(86399.0, 10.0, 1.0)
    log.pltit(12.0, 1.0, 100.0)
    log.gga(86400.0, 45.0, 126.0, 190.0, sep=10.0)  # 00:00:00.00 of the next day
    log.pashr(86400.0, 10.0, 1.0)
    log.pltit(14.0, 1.0, 102.0)
    logs.append(log)

    # 3. Valid sentences that carry nothing: no-fix GGA, void RMC, other PASHR, AIS.
    log = Log("cold_start_no_fix", "a receiver starting: no-fix GGA with an empty time, void RMCs, then a fix")
    log.raw("$GPGGA,,,,,,0,00,99.99,,,,,,*48", "ok")
    log.raw("$GPRMC,,V,,,,,,,,,,N*53", "ok")
    log.raw(s("GPGSA,A,1,,,,,,,,,,,,,99.99,99.99,99.99"), "unknown")
    log.raw(s("GPGGA,095959.00,,,,,0,03,99.99,,,,,,"), "ok")
    log.raw(s("GPRMC,095959.00,V,,,,,,,,,,N"), "ok")
    log.raw(s("GPGGA,095959.00,,,,,0,03,99.99,,,,,,"), "ok")
    survey(log, 45.0, 126.0, 190.0, talker="GP", epochs=2)
    logs.append(log)

    log = Log("void_rmc_navigation_status", "NMEA 4.1 void RMC with its navigation status, lower-case checksum")
    log.raw("$GPRMC,205150.00,V,,,,,,,,,,,V*4a", "ok")
    log.raw(s("GPRMC,205151.00,V,,,,,,,,,,,V", lower=True), "ok")
    log.raw(s("GPGSV,1,1,02,05,,,31,12,,,28"), "unknown")
    survey(log, 45.0, 126.0, 190.0, t0=75112.0, talker="GP", epochs=2)
    logs.append(log)

    log = Log("ashtech_pashr_messages", "Ashtech PASHR messages besides the attitude one")
    log.raw(s("PASHR,POS,0,10,100000.00,4500.0000000,N,12600.0000000,E,190.000,,000.0,000.0,+000.0,01.0,00.8,00.6,"
              "00.5,GN00"), "unknown")
    log.raw("$PASHR,XMG,12,Solution valid*4A", "unknown")
    log.raw("$PASHR,LTN,3*3D", "unknown")
    survey(log, 45.0, 126.0, 190.0, epochs=3)
    log.raw(s("PASHR,ATT,36003.0,040.12,+01.20,-00.30,0.0020,0.0100,0"), "unknown")
    logs.append(log)

    log = Log("ais_interleaved", "AIS encapsulation (!AIVDM, !AIVDO) interleaved with the survey")
    log.raw(s("AIVDM,1,1,,A,15NPOOPP00o?b=bE`UNv4?w428D;,0", lead="!"), "unknown")
    survey(log, 59.9139, 10.7522, 3.0, epochs=2)
    log.raw(s("AIVDM,2,1,3,B,55NBsJ02>t@P<H4p0010PE:0pDr1@E=<000000t1`h;4<4ltN0Dm1TSm0,0", lead="!"), "unknown")
    log.raw(s("AIVDM,2,2,3,B,88888888880,2", lead="!"), "unknown")
    log.raw(s("AIVDO,1,1,,,B5NPOOP00Fr>vm5Pq<0Q3wvUoP06,0", lead="!"), "unknown")
    logs.append(log)

    log = Log("ublox_other_sentences", "u-blox style: GSA, GSV, VTG, GLL, ZDA, TXT and PUBX counted by type")
    log.raw(s("GNTXT,01,01,02,u-blox AG - www.u-blox.com"), "unknown")
    for k in range(2):
        t = 43200.0 + k
        log.raw(s("GNVTG,,T,,M,0.021,N,0.039,K,D"), "unknown")
        log.raw(s("GNGSA,A,3,05,12,15,18,25,29,,,,,,,1.21,0.68,1.00,1"), "unknown")
        log.raw(s("GPGSV,2,1,08,05,44,111,45,12,67,280,47,15,30,050,41,18,12,320,35"), "unknown")
        log.raw(s(f"GNZDA,{hms(t)},14,12,2026,00,00"), "unknown")
        log.raw(s(f"PUBX,00,{hms(t)},4500.0000000,N,12600.0000000,E,203.000,G3,2.1,3.0,0.020,0.00,0.010,,1.21,0.68,"
                  "1.00,12,0,0"), "unknown")
        epoch_of(t, 45.0, 126.0, 190.0, 50.0, 0.0, log)
        log.pltit(51.0 + k, 0.2, 333.3)
        log.raw(s(f"GNGLL,4500.0000000,N,12600.0000000,E,{hms(t)},A,D"), "unknown")
    logs.append(log)

    log = Log("rmc_mode_not_valid", "RMC of status A but mode N is void: no date from it")
    log.gga(36000.0, 45.0, 126.0, 190.0, sep=10.0)
    log.raw(s("GNRMC,100000.00,A,4500.0000000,N,12600.0000000,E,0.0,,141226,,,N"), "ok")
    log.pashr(36000.0, 10.0, 1.0)
    log.pltit(12.0, 1.0, 100.0, rejected="no date yet")
    survey(log, 45.0, 126.0, 190.0, t0=36001.0, epochs=2)
    logs.append(log)

    # 4. Framing.
    log = Log("stray_dollar", "a capture whose GGA lines start with $$ (the stray $ is not part of the checksum)")
    for k in range(3):
        t = 36000.0 + k
        log.gga(t, 45.0, 126.0, 190.0, sep=10.0, prefix="$")
        log.rmc(t, 45.0, 126.0)
        log.pashr(t, 10.0 + k, 1.0)
        log.pltit(15.0 + k, 1.0, 100.0 + k)
    logs.append(log)

    log = Log("binary_frames_before_sentences", "u-blox binary frames (UBX) before sentences on the same lines")
    ubx = bytes([0xB5, 0x62, 0x01, 0x07, 0x5C, 0x00]) + bytes((i * 37 + 11) % 256 for i in range(92)) + b"\x4f\x9e"
    ubx = ubx.replace(b"\r", b"\x0e").replace(b"\n", b"\x0b")
    dollar_inside = bytes([0xB5, 0x62, 0x01, 0x35, 0x08, 0x00, 0x24, 0x01, 0xFF, 0x24, 0x24, 0x7f, 0x00, 0x21, 0x02])
    for k in range(3):
        t = 36000.0 + k
        la, ns, _ = dm(45.0, True)
        lo, ew, _ = dm(126.0, False)
        body = log.gga(t, 45.0, 126.0, 190.0, sep=10.0)
        log.lines.pop()
        log.raw(ubx + s(body).encode(), "noise ok")
        log.rmc(t, 45.0, 126.0)
        log.raw(dollar_inside + s(f"GNGST,{hms(t)},0.9,0.020,0.015,35.0,0.018,0.016,0.030").encode(), "noise ok")
        log.pashr(t, 20.0, 0.5)
        log.pltit(21.0 + k, 0.5, 200.0 + k)
        log.raw(bytes([0xB5, 0x62, 0x0B, 0x04, 0x00]) + bytes(range(0x10, 0x30)), "noise")
    logs.append(log)

    log = Log("truPulse_cr_only", "a TruPulse with its line feed off: CR-only line endings", eol="\r")
    survey(log, 45.0, 126.0, 190.0, epochs=3, shot=lambda k: (100.0 + k, -2.0, 80.0 + k, "F"))
    logs.append(log)

    log = Log("mixed_line_endings", "LF, CR LF and CR line endings in one capture", eol="")
    survey(log, 45.0, 126.0, 190.0, epochs=3)
    endings = ["\n", "\r\n", "\r"]
    log.lines = [(data + endings[i % 3].encode(), v) for i, (data, v) in enumerate(log.lines)]
    logs.append(log)

    log = Log("glued_and_cut_sentences", "two sentences on one line, and a sentence cut by the next one")
    for k in range(2):
        t = 36000.0 + k
        gga = log.gga(t, 45.0, 126.0, 190.0, sep=10.0)
        log.lines.pop()
        la, ns, _ = dm(45.0, True)
        lo, ew, _ = dm(126.0, False)
        rmc = f"GNRMC,{hms(t)},A,{la},{ns},{lo},{ew},0.02,,141226,,,D"
        log.raw(s(gga) + s(rmc), "ok*2")
        log.raw("$GNGST," + hms(t) + ",0.9,0.02" + s(f"PASHR,{hms(t)},030.00,T,+0.30,+1.00,+0.00,0.010,0.010,0.050,2,1"),
                "ok checksum")
        log.attitude = (t, 30.0, 1.0)
        log.pltit(31.0, 1.0, 150.0)
    logs.append(log)

    log = Log("binary_after_sentences", "binary bytes and NULs after the checksum of a sentence")
    for k in range(2):
        t = 36000.0 + k
        body = log.gga(t, 45.0, 126.0, 190.0, sep=10.0)
        log.lines.pop()
        log.raw(s(body).encode() + b"\x00\x00\xb5\x62\x05\x01", "ok noise")
        log.rmc(t, 45.0, 126.0)
        log.pashr(t, 60.0, 2.0)
        log.pltit(61.0, 2.0, 75.0)
    logs.append(log)

    # 5. Format detection (read by import too): gpsd's JSON, binary first, text first.
    log = Log("gpsd_json_preamble", "a capture of gpsd's output: JSON preamble and reports with the raw NMEA")
    log.raw('{"class":"VERSION","release":"3.22","rev":"3.22","proto_major":3,"proto_minor":14}', "noise")
    log.raw('{"class":"DEVICES","devices":[{"class":"DEVICE","path":"/dev/ttyUSB0","driver":"NMEA0183",'
            '"activated":"2026-12-14T10:00:00.000Z","native":0,"bps":115200,"parity":"N","stopbits":1,'
            '"cycle":1.00}]}', "noise")
    log.raw('{"class":"WATCH","enable":true,"json":true,"nmea":true,"raw":0,"scaled":false,"timing":false,'
            '"split24":false,"pps":false}', "noise")
    for k in range(2):
        t = 36000.0 + k
        epoch_of(t, 45.0, 126.0, 190.0, 70.0, -1.0, log)
        log.raw('{"class":"TPV","device":"/dev/ttyUSB0","mode":3,"time":"2026-12-14T10:00:0%d.000Z",'
                '"lat":45.000000000,"lon":126.000000000,"altHAE":203.000,"altMSL":190.000}' % k, "noise")
        log.pltit(71.0, -1.0, 500.0)
    logs.append(log)

    log = Log("binary_first", "a log that starts with binary frames before any sentence")
    log.raw(bytes([0xB5, 0x62, 0x06, 0x8A, 0x09, 0x00, 0x00, 0x01, 0x00, 0x00, 0x21, 0x00, 0x11, 0x20, 0x08, 0xF4,
                   0x51]), "noise")
    log.raw(bytes(range(0x80, 0xC0)), "noise")
    survey(log, 45.0, 126.0, 190.0, epochs=2)
    logs.append(log)

    log = Log("text_header_first", "a logger's text header, then the stream")
    log.raw("Logging started 2026-12-14 10:00:00", "noise")
    log.raw("Port: /dev/ttyUSB0 115200 8N1", "noise")
    log.raw("time,kind,name (not a CSV)", "noise")
    survey(log, 45.0, 126.0, 190.0, epochs=2)
    logs.append(log)

    # 6. Reasons: why the fixes near a shot were refused; unused sentences are not bad lines.
    log = Log("shots_after_no_fix", "shots while the receiver reports no fix: the reason is the fixes' quality")
    log.rmc(36000.0, 45.0, 126.0)
    for k in range(2):
        log.raw(s(f"GNGGA,{hms(36000.0 + k)},,,,,0,04,25.0,,,,,,"), "ok")
        log.tick(36000.0 + k)
        log.pashr(36000.0 + k, 10.0, 1.0)
        log.pltit(12.0, 1.0, 100.0, rejected="no usable GNSS fix near the shot: the GGA at line %d (0.00 s from it) "
                                             "was refused: fix quality 0 (the receiver had no fix)" % (2 + 3 * k))
    logs.append(log)

    log = Log("gsa_gsv_are_not_bad_lines", "a receiver that sends GSA and GSV every second")
    for k in range(3):
        t = 36000.0 + k
        log.raw(s("GNGSA,A,3,05,12,15,18,25,29,,,,,,,1.21,0.68,1.00,1"), "unknown")
        log.raw(s("GNGSA,A,3,65,66,72,,,,,,,,,,1.21,0.68,1.00,2"), "unknown")
        log.raw(s("GPGSV,2,1,08,05,44,111,45,12,67,280,47,15,30,050,41,18,12,320,35"), "unknown")
        log.raw(s("GPGSV,2,2,08,25,55,200,44,29,22,140,39,31,05,010,,33,,,36"), "unknown")
        log.raw(s("GLGSV,1,1,03,65,40,090,40,66,70,300,42,72,15,200,33"), "unknown")
        epoch_of(t, 45.0, 126.0, 190.0, 80.0, 0.5, log)
        log.pltit(82.0 + k, 0.5, 90.0 + k)
    logs.append(log)

    # 7. Fix quality.
    log = Log("quality_manual_input", "GGA of quality 7 (manual input) are refused, and the shot says why")
    log.rmc(36000.0, 45.0, 126.0)
    log.gga(36000.0, 45.0, 126.0, 190.0, sep=10.0, q=7, sats=0, hdop="0.0", used=False)
    log.pashr(36000.0, 10.0, 1.0)
    log.pltit(12.0, 1.0, 100.0, rejected="no usable GNSS fix near the shot: the GGA at line 2 (0.00 s from it) was "
                                         "refused: fix quality 7 (manual input)")
    survey(log, 45.0, 126.0, 190.0, t0=36005.0, epochs=2)
    logs.append(log)

    log = Log("quality_simulator", "GGA of quality 8 (simulator) are refused")
    log.rmc(36000.0, 45.0, 126.0)
    for k in range(2):
        log.gga(36000.0 + k, 45.0, 126.0, 190.0, sep=10.0, q=8, used=False)
        log.pashr(36000.0 + k, 10.0, 1.0)
        log.pltit(12.0, 1.0, 100.0, rejected="no usable GNSS fix near the shot: the GGA at line %d (0.00 s from it) "
                                             "was refused: fix quality 8 (simulator)" % (2 + 3 * k))
    logs.append(log)

    log = Log("dead_reckoning", "GGA of quality 6 (dead reckoning, 0 satellites, HDOP 50) used with a note")
    survey(log, 45.0, 126.0, 190.0, epochs=2)
    log.gga(36002.0, 45.00001, 126.0, 190.5, sep=13.0, q=6, sats=0, hdop="50.0")
    log.pashr(36002.0, 44.0, 1.0)
    log.pltit(45.0, 1.0, 222.0)
    log.messages.append("dead_reckoning.nmea:11: GGA fix quality 6 (dead reckoning) used as survey fixes")
    logs.append(log)

    log = Log("dead_reckoning_refused", "the same fixes refused with --refuse-dead-reckoning",
              options={"refuse_dead_reckoning": True})
    survey(log, 45.0, 126.0, 190.0, epochs=1)
    log.gga(36005.0, 45.00001, 126.0, 190.5, sep=13.0, q=6, sats=0, hdop="50.0", used=False)
    log.pashr(36005.0, 44.0, 1.0)
    log.pltit(45.0, 1.0, 222.0, rejected="no usable GNSS fix near the shot: the GGA at line 6 (0.00 s from it) was "
                                         "refused: fix quality 6 (dead reckoning), refused as asked")
    logs.append(log)

    log = Log("quality_kept_with_the_shot", "fixes of quality 1, 2, 4, 5 and 9, each kept with its shot")
    for k, q in enumerate([1, 2, 4, 5, 9]):
        t = 36000.0 + k
        epoch_of(t, 45.0 + 1e-5 * k, 126.0, 190.0, 100.0, 0.0, log, q=q)
        log.pltit(100.0 + k, 0.1 * k, 300.0)
    logs.append(log)

    # 8. THS.
    log = Log("ths_heading", "an INS that sends THS (true heading and mode) besides PASHR without heading",
              options={"attitude": "ins"})
    log.rmc(36000.0, 45.0, 126.0)
    for k in range(3):
        t = 36000.0 + k
        log.gga(t, 45.0, 126.0, 190.0, sep=10.0)
        log.raw(s(f"PASHR,{hms(t)},,T,+0.20,{-1.0 + k:+.2f},+0.00,0.010,0.010,,2,1"), "ok")
        log.raw(s(f"INTHS,{120.0 + k:.2f},{'A' if k != 1 else 'E'}"), "ok")
        log.attitude = (t, 120.0 + k, -1.0 + k)
        log.pltit(None, None, 321.0, ins=True)
    logs.append(log)

    log = Log("ths_modes", "THS modes: V (not valid), M (manual), S (simulator) give no heading; a bad mode")
    log.rmc(36000.0, 45.0, 126.0)
    log.gga(36000.0, 45.0, 126.0, 190.0, sep=10.0)
    log.raw(s("GPTHS,77.50,V"), "ok")
    log.raw(s("GPTHS,77.50,M"), "ok")
    log.raw(s("GPTHS,77.50,S"), "ok")
    log.raw(s("GPTHS,,V"), "ok")
    log.raw(s("GPTHS,77.50,X"), "malformed")
    log.pltit(None, 1.0, 100.0, rejected="no INS heading (PASHR, HDT or THS) in the stream yet")
    log.gga(36003.0, 45.0, 126.0, 190.0, sep=10.0)  # settles the first shot: no heading came
    log.raw(s("GPTHS,78.25,A"), "ok")
    log.attitude = (36003.0, 78.25, 0.0)
    log.pltit(None, 1.0, 100.0)  # the THS heading and the laser's inclination
    logs.append(log)

    # Sentences that do break their format, and bad checksums.
    log = Log("malformed_and_bad_checksums", "real faults: a wrong checksum, a cut line, fields out of domain")
    survey(log, 45.0, 126.0, 190.0, epochs=2)
    gga = s("GNGGA,100002.00,4500.0000000,N,12600.0000000,E,4,14,0.8,190.000,M,13.000,M,1.2,0000")
    log.raw(gga[:-2] + ("00" if gga[-2:] != "00" else "01"), "checksum")
    log.raw(gga[:40], "checksum")
    log.raw(s("GNGGA,100002.00,4500.0000000,X,12600.0000000,E,4,14,0.8,190.000,M,13.000,M,1.2,0000"), "malformed")
    log.raw(s("GNGGA,100002.00,4575.0000000,N,12600.0000000,E,4,14,0.8,190.000,M,13.000,M,1.2,0000"), "malformed")
    log.raw(s("GNGGA,100002.00,4500.0000000,N,12600.0000000,E,Q,14,0.8,190.000,M,13.000,M,1.2,0000"), "malformed")
    log.raw(s("GNGGA,100002.00,4500.0000000,N,12600.0000000,E,4,14,0.8,190.000,F,13.000,M,1.2,0000"), "malformed")
    log.raw(s("GNRMC,100002.00,A,4500.0000000,N,12600.0000000,E,0.02,,311326,,,D"), "malformed")
    log.raw(s("GNRMC,100002.00,A,4500.0000000,N,12600.0000000,E,0.02,,,,,D"), "malformed")
    log.raw(s("PASHR,100002.00,030.00,T,+0.30,+95.00,+0.00,0.010,0.010,0.050,2,1"), "malformed")
    log.raw(s("PLTIT,HV,10.00,Q,45.00,D,1.00,D,10.00,Q"), "malformed")
    log.raw(s("GNGGA,1000,4500.0000000,N,12600.0000000,E,4,14,0.8,190.000,M,13.000,M,1.2,0000"), "malformed")
    log.raw(s("GNGGA,100002.00,4500.0000000,N"), "malformed")
    log.raw("$GNRMC,100002.00,A*ZZ", "checksum")
    log.messages += ["malformed_and_bad_checksums.nmea:11: checksum",
                     "malformed_and_bad_checksums.nmea:12: '$GNGGA,100002.00,4500.0000000,N,12600.00' has no checksum",
                     "malformed_and_bad_checksums.nmea:13: GGA latitude hemisphere: 'X' (expected N or S)",
                     "malformed_and_bad_checksums.nmea:15: GGA fix quality: 'Q' (expected a digit, 0 to 9)",
                     "malformed_and_bad_checksums.nmea:16: GGA altitude unit: 'F' (expected M, or empty for metres)",
                     "malformed_and_bad_checksums.nmea:17: RMC date: '311326' (expected ddmmyy)",
                     "malformed_and_bad_checksums.nmea:23: checksum 'ZZ' is not two hexadecimal digits"]
    logs.append(log)

    log = Log("hdt_and_feet", "HDT heading for shots with an empty azimuth; distances in feet and yards")
    log.rmc(36000.0, 45.0, 126.0)
    for k in range(2):
        t = 36000.0 + k
        log.gga(t, 45.0, 126.0, 190.0, sep=10.0)
        log.raw(s(f"PASHR,{hms(t)},,T,+0.20,+1.50,+0.00,0.010,0.010,,2,1"), "ok")
        log.raw(s(f"HEHDT,{250.0 + k:.2f},T"), "ok")
        log.attitude = (t, 250.0 + k, 1.5)
        log.pltit(None, 1.5, 700.0 + k, unit="F" if k == 0 else "Y", trailing_comma=True)
    logs.append(log)

    return logs


def main():
    manifest = []
    for log in corpus():
        manifest.append(log.write())
    with open(os.path.join(HERE, "corpus.json"), "w") as f:
        json.dump({"about": "Written by make_corpus.py: per log its options, the verdict of every line, its counts, "
                            "messages expected on stderr and the truth of its shots.", "logs": manifest}, f, indent=1)
        f.write("\n")
    print(f"wrote {len(manifest)} logs, {sum(len(m['verdicts']) for m in manifest)} lines, "
          f"{sum(len(m['shots']) for m in manifest)} shots")


if __name__ == "__main__":
    main()
