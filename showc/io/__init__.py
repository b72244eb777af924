"""Files in and out: atomic writes, the MCAP contract (write and read), its metadata,
CSV and NPZ exports, and an MCAP's attachments.

Only :mod:`showc.io.mcap_write` and :mod:`showc.io.mcap_read` import ``mcap`` /
``foxglove`` / ``mcap_protobuf``; nothing here imports them at package import.
"""
