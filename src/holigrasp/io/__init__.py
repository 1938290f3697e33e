"""Readers and writers: MCAP with ROS 2 schemas, Parquet tables, atomic file replacement."""
