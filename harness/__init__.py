"""harness: vision-only landing experiments after Sharon, Liberzon & Ma."""

__version__ = "0.1.0"
