"""Figures: chapter 3, chapter 4 and any walk."""
