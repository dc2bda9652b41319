from typing import Any

from rest_framework.exceptions import ValidationError
from rest_framework.pagination import PageNumberPagination


class Pagination(PageNumberPagination):
    """Pages of ``page_size`` items (default ``PAGE_SIZE``, at most 200; a larger one is
    cut to 200). A ``page_size`` that is not a whole number of 1 or more is a 400 naming
    it: it was ignored, and the client got pages of another size without a word."""

    page_size_query_param = "page_size"
    max_page_size = 200

    def get_page_size(self, request: Any) -> Any:
        raw = request.query_params.get(self.page_size_query_param)
        if raw is not None:
            try:
                ok = int(raw) >= 1
            except ValueError:
                ok = False
            if not ok:
                raise ValidationError(
                    {
                        self.page_size_query_param: [
                            "expected a whole number of 1 or more (a page holds at most"
                            f" {self.max_page_size})"
                        ]
                    }
                )
        return super().get_page_size(request)
