"""What a flight leaves behind: the run folder (:class:`harness.runfolder.folder.RunFolder`, the
one type that reads and writes it), atomic writes, provenance and a run's figures."""
