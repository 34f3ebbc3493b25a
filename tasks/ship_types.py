"""AIS ship-type vocabulary: config names to code ranges, and text labels to codes."""

SHIP_TYPE_CODES: dict[str, tuple[int, ...]] = {
    "wig": tuple(range(20, 30)),
    "fishing": (30,),
    "towing": (31, 32),
    "dredging": (33,),
    "diving": (34,),
    "military": (35,),
    "sailing": (36,),
    "pleasure": (37,),
    "hsc": tuple(range(40, 50)),
    "pilot": (50,),
    "sar": (51,),
    "tug": (52,),
    "port_tender": (53,),
    "anti_pollution": (54,),
    "law_enforcement": (55,),
    "medical": (58,),
    "passenger": tuple(range(60, 70)),
    "cargo": tuple(range(70, 80)),
    "tanker": tuple(range(80, 90)),
    "other": tuple(range(90, 100)),
}

# Danish Maritime Authority writes the type as text; each maps to the first code of its class.
DMA_SHIP_TYPE_TEXT: dict[str, int] = {
    "WIG": 20,
    "Fishing": 30,
    "Towing": 31,
    "Towing long/wide": 32,
    "Dredging": 33,
    "Diving": 34,
    "Military": 35,
    "Sailing": 36,
    "Pleasure": 37,
    "HSC": 40,
    "Pilot": 50,
    "SAR": 51,
    "Tug": 52,
    "Port tender": 53,
    "Anti-pollution": 54,
    "Law enforcement": 55,
    "Medical": 58,
    "Not party to conflict": 59,
    "Passenger": 60,
    "Cargo": 70,
    "Tanker": 80,
    "Other": 90,
}


def codes_for(names: list[str | int]) -> list[int]:
    """Expand ship-type names (or raw codes) into the sorted list of AIS codes they cover."""
    codes: set[int] = set()
    for name in names:
        if isinstance(name, int):
            codes.add(name)
        else:
            codes.update(SHIP_TYPE_CODES[name])
    return sorted(codes)


SHIP_GROUPS = ("cargo", "tanker", "passenger", "fishing", "towing", "other")
_GROUP_OF = {
    **{code: 0 for code in SHIP_TYPE_CODES["cargo"]},
    **{code: 1 for code in SHIP_TYPE_CODES["tanker"]},
    **{code: 2 for code in SHIP_TYPE_CODES["passenger"]},
    **{code: 3 for code in SHIP_TYPE_CODES["fishing"]},
    **{code: 4 for code in SHIP_TYPE_CODES["towing"] + SHIP_TYPE_CODES["tug"]},
}


def ship_group_codes(ship_types: list[int | None]) -> list[int]:
    """Each AIS ship type's group as an index into SHIP_GROUPS (unknown codes: `other`); the
    same grouping as `fct_strata`'s."""
    return [_GROUP_OF.get(code, len(SHIP_GROUPS) - 1) for code in ship_types]
