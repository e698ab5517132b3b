"""The model ids GEAR 2018 gives a trial file's parts, in the order its ``gear.py`` gives them.

``gear.py`` ran under Python 2. It hands out ids per product type, in the order it meets the parts
(``get_next_model_id``): 1, 2, 3... or, with ``random_seed``, 30 ids per type drawn from 0..149
(:func:`gear_random_ids`). It meets them walking dicts built by PyYAML: the file's top-level keys
(``models_over_bins`` and ``models_to_spawn`` both take ids), the bins of ``models_over_bins``,
each bin's product types, the frames of ``models_to_spawn`` and their models. A Python 2 dict
iterates in the order of its hash table, not in insertion order: qual1b's bins come out as bin5,
bin1, bin3, bin2, so its two rods in bin1 are its seventh and eighth (``piston_rod_part_2`` and
``_91``), after the six in bin5. :func:`py2_dict_order` gives that order for string keys, so a
trial file's ``faulty_products`` name the parts GEAR makes faulty.

Pure: no imports beyond the standard library.
"""
from __future__ import annotations

import random
from typing import Dict, Iterable, List, Optional, Sequence

#: GEAR 2018's ``possible_products``, in its order: each type takes the next 30 random ids.
GEAR_PRODUCT_ORDER = ("disk_part", "gasket_part", "gear_part", "piston_rod_part", "pulley_part")
RANDOM_ID_POOL_SIZE = 150
RANDOM_IDS_PER_TYPE = 30

_MASK_64 = (1 << 64) - 1
_PY2_MIN_DICT_SIZE = 8


def gear_random_ids(seed: int) -> Dict[str, List[int]]:
    """GEAR 2018's model ids per type for ``random_seed`` ``seed``: its ``gear.py`` seeds Python's
    generator, draws ``random.sample(range(150), 150)`` and hands 30 ids to each of its
    ``possible_products`` in turn. GEAR ran under Python 2, whose ``sample`` picks index
    ``int(random() * (n - i))`` from a shrinking pool; the same Mersenne Twister (seeded alike from
    an integer) gives the same ``random()`` stream here, so the ids are GEAR's."""
    rng = random.Random(seed)
    pool = list(range(RANDOM_ID_POOL_SIZE))
    drawn = []
    for i in range(RANDOM_ID_POOL_SIZE):
        j = int(rng.random() * (RANDOM_ID_POOL_SIZE - i))
        drawn.append(pool[j])
        pool[j] = pool[RANDOM_ID_POOL_SIZE - i - 1]
    return {product_type: drawn[index * RANDOM_IDS_PER_TYPE:(index + 1) * RANDOM_IDS_PER_TYPE]
            for index, product_type in enumerate(GEAR_PRODUCT_ORDER)}


def py2_str_hash(text: str) -> int:
    """Python 2.7's ``hash`` of a str of ASCII characters on a 64-bit machine (no hash
    randomisation, Python 2's default): the unsigned value its dicts index with."""
    if not text:
        return 0
    value = (ord(text[0]) << 7) & _MASK_64
    for char in text:
        value = ((1000003 * value) & _MASK_64) ^ ord(char)
    value ^= len(text)
    if value == _MASK_64:          # -1 is reserved for errors: Python 2 returns -2
        value = _MASK_64 - 1
    return value


def _insert(table: List[Optional[str]], key: str) -> None:
    """Python 2.7's ``insertdict_clean``: open addressing with its perturbed probe sequence."""
    mask = len(table) - 1
    index = perturb = py2_str_hash(key)
    slot = index & mask
    while table[slot] is not None:
        index = ((index << 2) + index + perturb + 1) & _MASK_64
        perturb >>= 5
        slot = index & mask
    table[slot] = key


def py2_dict_order(keys: Sequence[str]) -> List[str]:
    """The order a Python 2.7 dict iterates ``keys`` (distinct strs) inserted in this order,
    as PyYAML builds a mapping from a file (nothing is deleted).

    The table starts at 8 slots and, once two thirds are used, is rebuilt with the smallest power
    of two above four times the keys (what ``dictresize`` does), re-inserting in slot order.
    """
    table: List[Optional[str]] = [None] * _PY2_MIN_DICT_SIZE
    used = 0
    for key in keys:
        _insert(table, key)
        used += 1
        if used * 3 >= len(table) * 2:
            size = _PY2_MIN_DICT_SIZE
            while size <= used * (4 if used <= 50000 else 2):
                size <<= 1
            old, table = table, [None] * size
            for entry in old:
                if entry is not None:
                    _insert(table, entry)
    return [entry for entry in table if entry is not None]


def py2_ranks(keys: Iterable[object]) -> Dict[str, int]:
    """Each key (as str) -> its place in :func:`py2_dict_order` of ``keys`` in their order (a
    mapping's keys as PyYAML read them from the file)."""
    return {key: rank for rank, key in enumerate(py2_dict_order([str(k) for k in keys]))}
