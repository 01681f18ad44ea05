"""simba: motion planning under motion and sensing uncertainty for LTLf tasks (Planning with SiMBA, ICRA 2023)."""

__version__ = "0.1.0"
