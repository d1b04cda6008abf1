"""Runs and live LCM traffic in Foxglove: the topics of a run (topics, scene), an MCAP file of a Run
(mcap_export), the live LCM -> WebSocket bridge (bridge), the layout that opens their panels (layout),
and the `mcbf export` and `mcbf foxglove` commands (cli). docs/foxglove.md describes every topic."""
