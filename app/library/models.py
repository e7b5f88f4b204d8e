"""The design library's tables (SQLAlchemy 2.0 declarative), as of the head migration.

``library_designs``: one row per named design (``name`` unique, 1-120 characters).
``library_versions``: one row per save of a name: ``version`` 1, 2, ... unique per design,
the design JSON, the results summary JSON, notes, tags (newline-separated text, so a
case-insensitive LIKE finds them on every database), the creation time (UTC), and — since
migration 0002 — ``kind`` (``"design"`` or ``"sized"``) and ``sizing`` (the sizing options
and history of a sized result, JSON).

Change these only together with a new revision in :mod:`app.library.migrations`.
"""
from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import JSON, DateTime, ForeignKey, Index, Integer, String, Text, UniqueConstraint
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

NAME_MAX_CHARS = 120
KIND_MAX_CHARS = 16


class Base(DeclarativeBase):
    pass


class DesignRow(Base):
    """A named design (its versions in :class:`VersionRow`)."""

    __tablename__ = "library_designs"
    __table_args__ = (UniqueConstraint("name", name="uq_library_designs_name"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    name: Mapped[str] = mapped_column(String(NAME_MAX_CHARS), nullable=False)
    created: Mapped[datetime] = mapped_column(DateTime(timezone=True), nullable=False)
    versions: Mapped[list["VersionRow"]] = relationship(
        back_populates="parent", cascade="all, delete-orphan", passive_deletes=True)


class VersionRow(Base):
    """One saved version of a named design."""

    __tablename__ = "library_versions"
    __table_args__ = (
        UniqueConstraint("design_id", "version", name="uq_library_versions_design_version"),
        Index("ix_library_versions_created", "created"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    design_id: Mapped[int] = mapped_column(
        ForeignKey("library_designs.id", ondelete="CASCADE", name="fk_library_versions_design"), nullable=False)
    version: Mapped[int] = mapped_column(Integer, nullable=False)
    notes: Mapped[str] = mapped_column(Text, nullable=False, default="")
    tags: Mapped[str] = mapped_column(Text, nullable=False, default="")
    created: Mapped[datetime] = mapped_column(DateTime(timezone=True), nullable=False)
    summary: Mapped[dict[str, Any]] = mapped_column(JSON, nullable=False)
    design: Mapped[dict[str, Any]] = mapped_column(JSON, nullable=False)
    kind: Mapped[str] = mapped_column(String(KIND_MAX_CHARS), nullable=False, default="design",
                                      server_default="design")
    sizing: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)

    parent: Mapped[DesignRow] = relationship(back_populates="versions")
