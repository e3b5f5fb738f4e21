"""moto_exu: race-motorcycle performance studies after Cossalter, Da Lio, Lot and Fabbri (1999).

The public API a script imports is re-exported here.
"""

__version__ = "0.1.0"
