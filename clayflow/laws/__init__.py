"""Sphere laws: normal families, tangential laws, tables, per-type-pair laws and checks."""

from clayflow.laws.continuum import continuum_pressure
from clayflow.laws.normal import (LAW_FAMILIES, BarrierWellLaw, LinearSpringLaw, SphereLaw, TabulatedLaw,
                     make_law)
from clayflow.laws.pairs import TYPE_PAIRS, check_pair_tables, pair_laws, pair_tangential_laws, table_laws
from clayflow.laws.tables import TABLE_KEYWORD, Table, TableCheck, check_table, read_table, tabulate, write_table
from clayflow.laws.tangential import (DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM, TANGENTIAL_KINDS, UNLIMITED_MU,
                         TangentialLaw, WithoutContactSpring, contact_spring, granular_fit)

__all__ = ["BarrierWellLaw", "DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM", "LAW_FAMILIES",
           "LinearSpringLaw", "SphereLaw", "TABLE_KEYWORD", "TANGENTIAL_KINDS", "TYPE_PAIRS",
           "Table", "TableCheck", "TabulatedLaw", "TangentialLaw", "UNLIMITED_MU",
           "WithoutContactSpring", "check_pair_tables", "check_table", "contact_spring",
           "continuum_pressure", "granular_fit", "make_law", "pair_laws", "pair_tangential_laws",
           "read_table", "table_laws", "tabulate", "write_table"]
