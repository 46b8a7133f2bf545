"""Sweeps: many seeds and settings of one experiment as independent tasks on Ray.

``tasks`` expands seeds × ``--set`` values into tasks with run ids, ``worker`` records one task
where Ray runs it and returns the log's bytes, ``execute`` starts or joins Ray, ``manifest``
keeps ``DIR/sweep.json`` and the folder's files, ``run`` drives a sweep, ``project`` projects
its logs into Neo4j and Parquet.
"""
