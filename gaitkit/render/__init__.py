"""Presentation of analysed gaits and evolution runs: terminal diagrams, matplotlib figures, the HTML report."""
